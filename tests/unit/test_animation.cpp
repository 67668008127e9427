// The cameras of the command line's and Python's animations (modules/data/animation.h) against
// the cameras their definition gives, computed here independently: an orbit turns about the
// camera's up axis through the target by 360 i / N degrees at a fixed distance; a camera path
// passes exactly through its keyframes, interpolates linearly between them (up renormalised)
// and animates its properties the same way, integers rounded.

#include <gtest/gtest.h>

#include <cmath>

#include "core/network.h"
#include "data/animation.h"
#include "data/data_properties.h"
#include "processors/rendering/fragment_collector.h"

namespace strata {
namespace {

void expectNear(const glm::dvec3& a, const glm::dvec3& b, const char* what) {
    EXPECT_LT(glm::length(a - b), 1e-9) << what << ": (" << a.x << ", " << a.y << ", " << a.z
                                        << ") vs (" << b.x << ", " << b.y << ", " << b.z << ")";
}

TEST(Animation, AnOrbitTurnsAboutUpThroughTheTarget) {
    Network network;
    auto& collect = network.emplace<FragmentCollector>("collect");
    Camera base;
    base.from = {13.0, 2.0, 3.0};
    base.to = {3.0, 2.0, 3.0};
    base.up = {0.0, 0.0, 2.0};  // not unit length: the axis is its direction
    collect.camera().set(base);
    const Animation a = orbitAnimation(network, 8, "test");
    EXPECT_EQ(a.camera, collect.findProperty("camera"));
    ASSERT_EQ(a.cameras.size(), 8u);
    EXPECT_TRUE(a.properties.empty());
    for (int i = 0; i < 8; ++i) {
        SCOPED_TRACE(i);
        const double angle = 2.0 * M_PI * i / 8.0;
        // About +z through (3, 2, 3), counter-clockwise seen from above (right-handed).
        expectNear(a.cameras[i].from,
                   base.to + glm::dvec3(10.0 * std::cos(angle), 10.0 * std::sin(angle), 0.0),
                   "from");
        expectNear(a.cameras[i].to, base.to, "to");
        expectNear(a.cameras[i].up, {0.0, 0.0, 1.0}, "up");
        EXPECT_EQ(a.cameras[i].fovY, base.fovY);
    }
    Network empty;
    EXPECT_THROW(
        {
            try {
                orbitAnimation(empty, 4, "w.json: --orbit");
            } catch (const Error& e) {
                EXPECT_STREQ(e.what(),
                             "w.json: --orbit needs a view to turn (a FragmentCollector)");
                throw;
            }
        },
        Error);
}

TEST(Animation, ACameraPathPassesThroughItsKeyframesAndInterpolatesBetween) {
    Network network;
    network.emplace<FragmentCollector>("collect");
    const Json paths = Json::parse(R"({"fly": {"camera": "collect.camera", "frames": 5,
        "keyframes": [{"from": [0, 0, 10], "to": [0, 0, 0], "up": [0, 1, 0], "fovY": 30},
                      {"from": [10, 0, 0], "to": [1, 1, 1], "up": [1, 0, 0], "fovY": 50},
                      {"from": [0, 10, 0], "to": [2, 2, 2], "up": [0, 0, 1], "fovY": 20}],
        "properties": {"collect.maxDepth": [8, 16, 64], "collect.discardMargin": [0.0, 0.5, 1.0]}}})");
    network.setCameraPaths(paths);
    const Animation a = pathAnimation(network, "fly", "w.json: cameraPaths.fly");
    ASSERT_EQ(a.cameras.size(), 5u);
    // Frames 0, 2 and 4 are the keyframes (t = 0, 1, 2).
    for (int k = 0; k < 3; ++k) {
        const Camera key = PropertyTraits<Camera>::fromJson(paths["fly"]["keyframes"][k], "key");
        SCOPED_TRACE(k);
        expectNear(a.cameras[2 * k].from, key.from, "from");
        expectNear(a.cameras[2 * k].to, key.to, "to");
        expectNear(a.cameras[2 * k].up, glm::normalize(key.up), "up");
        EXPECT_DOUBLE_EQ(a.cameras[2 * k].fovY, key.fovY);
    }
    // Frame 1 halfway between keyframes 0 and 1, frame 3 between 1 and 2.
    expectNear(a.cameras[1].from, {5.0, 0.0, 5.0}, "from 1");
    expectNear(a.cameras[1].to, {0.5, 0.5, 0.5}, "to 1");
    expectNear(a.cameras[1].up, glm::normalize(glm::dvec3(0.5, 0.5, 0.0)), "up 1");
    EXPECT_DOUBLE_EQ(a.cameras[1].fovY, 40.0);
    expectNear(a.cameras[3].from, {5.0, 5.0, 0.0}, "from 3");
    EXPECT_DOUBLE_EQ(a.cameras[3].fovY, 35.0);
    ASSERT_EQ(a.properties.size(), 2u);
    EXPECT_EQ(a.properties[0].path, "collect.maxDepth");
    EXPECT_EQ(a.properties[0].values, (std::vector<Json>{8, 12, 16, 40, 64}));  // rounded ints
    EXPECT_EQ(a.properties[1].values, (std::vector<Json>{0.0, 0.25, 0.5, 0.75, 1.0}));
}

TEST(Animation, InterpolatedValuesHoldWhatIsNotANumber) {
    EXPECT_EQ(interpolateValue(Json("hann"), Json("box"), 0.7, false), Json("hann"));
    EXPECT_EQ(interpolateValue(Json::array({0.0, 2.0}), Json::array({1.0, 4.0}), 0.5, false),
              Json::array({0.5, 3.0}));
    EXPECT_EQ(interpolateValue(Json::array({0.0, "x"}), Json::array({1.0, "y"}), 0.5, false),
              Json::array({0.0, "x"}));
    EXPECT_EQ(interpolateValue(Json(1), Json(2), 0.5, true), Json(2));  // llround: half away
}

}  // namespace
}  // namespace strata
