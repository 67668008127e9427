// Early fragment discarding: the previous frame's opaque-enough depth lets a moving camera skip
// fragments behind it (plus a margin). A still frame must be exactly the full frame; during
// motion the error must stay small; the margin must mean what it says.

#include <gtest/gtest.h>

#include <cstdlib>

#include <cmath>
#include <cstdio>

#include "algorithm/primitives.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "data/data_properties.h"
#include "hybrid/hybrid_module.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "render_fixture.h"

namespace strata {
namespace {

using test::ImageCapture;
using test::MeshInput;

std::shared_ptr<Mesh> wall(double z, glm::vec3 color, float opacity) {
    auto mesh = test::quad(50.0, z, color);
    mesh->opacity = opacity;
    return mesh;
}

struct Scene {
    Network network;
    FragmentCollector& collect = network.emplace<FragmentCollector>("collect");
    HybridCompositor& compose = network.emplace<HybridCompositor>("compose");
    ImageCapture& capture = network.emplace<ImageCapture>("capture");
    std::vector<MeshInput*> inputs;

    explicit Scene(const std::vector<std::shared_ptr<Mesh>>& meshes, const Camera& camera) {
        network.connect("collect.fragments", "compose.fragments");
        network.connect("compose.image", "capture.image");
        for (std::size_t i = 0; i < meshes.size(); ++i) {
            auto& input = network.emplace<MeshInput>("m" + std::to_string(i));
            network.connect("m" + std::to_string(i) + ".mesh", "collect.meshes");
            input.set(meshes[i]);
            inputs.push_back(&input);
        }
        collect.size().set({24, 16});
        collect.camera().set(camera);
        set(collect, "layout", "linkedList");
    }
    static void set(Processor& p, const char* name, const Json& v) {
        p.property(name)->setJson(v, name);
    }
    const Image& render() {
        collect.invalidate(InvalidationLevel::Output);
        network.compile().run();
        return *capture.image;
    }
};

Camera orthographicDownZ() {
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.from = {0, 0, 10};
    c.height = 4;
    return c;
}

// Two 0.95 walls make each pixel 0.9975 opaque at ray depth 1.5 (depthOpacity 0.99), with
// walls behind at ray depths 2.0, 5.0 and 10.0.
std::vector<std::shared_ptr<Mesh>> walls() {
    return {wall(9.0, {0.9f, 0.2f, 0.1f}, 0.95f), wall(8.5, {0.2f, 0.8f, 0.1f}, 0.95f),
            wall(8.0, {0.1f, 0.2f, 0.9f}, 0.5f), wall(5.0, {0.9f, 0.9f, 0.1f}, 0.5f),
            wall(0.0, {0.1f, 0.9f, 0.9f}, 0.5f)};
}

TEST(EarlyDiscard, StillFrameIsBitIdenticalToDiscardingOff) {
    Scene off(walls(), orthographicDownZ());
    const std::vector<glm::vec4> exact = off.render().color;
    Scene on(walls(), orthographicDownZ());
    Scene::set(on.collect, "earlyDiscard", true);
    on.render();                          // records the depths
    EXPECT_EQ(on.render().color, exact);  // camera not moving: a full frame
    EXPECT_EQ(on.collect.statistics()["earlyDiscard"], "idle");
    // Moving, then stopping again: the still frame is complete again.
    Scene::set(on.collect, "cameraMoving", true);
    on.render();
    EXPECT_EQ(on.collect.statistics()["earlyDiscard"], "active");
    Scene::set(on.collect, "cameraMoving", false);
    EXPECT_EQ(on.render().color, exact);
}

// Early discarding keeps each tile's depths in its place: a moving tiled frame discards the
// same fragments as the untiled one and gives its image, with tiles that share the frame's
// targets (bit for bit) and with tiles that have their own (a budget too small for the frame's
// targets; these walls are axis-parallel, so nothing rounds differently either).
TEST(EarlyDiscard, TilesDiscardLikeTheWholeFrame) {
    const auto moving = [](Scene& scene) {
        Scene::set(scene.collect, "earlyDiscard", true);
        scene.render();  // records the depths
        Scene::set(scene.collect, "cameraMoving", true);
        const std::vector<glm::vec4> image = scene.render().color;
        EXPECT_EQ(scene.collect.statistics()["earlyDiscard"], "active");
        return std::make_pair(image, scene.collect.statistics()["discardedFragments"]);
    };
    Scene whole(walls(), orthographicDownZ());
    const auto [image, discarded] = moving(whole);
    ASSERT_GT(discarded.get<int>(), 0);
    for (const char* budget : {"", "2K"}) {
        SCOPED_TRACE(budget);
        if (*budget)
            setenv("STRATA_TILE_BUDGET", budget, 1);
        Scene tiled(walls(), orthographicDownZ());
        Scene::set(tiled.collect, "tileSize", Json::array({7, 5}));
        const auto [tiledImage, tiledDiscarded] = moving(tiled);
        unsetenv("STRATA_TILE_BUDGET");
        EXPECT_EQ(tiled.compose.statistics()["tiles"], 16);
        EXPECT_EQ(tiled.collect.statistics()["exactTiles"], !*budget);
        EXPECT_EQ(tiledImage, image);
        EXPECT_EQ(tiledDiscarded, discarded);
    }
}

TEST(EarlyDiscard, MarginMeansAFractionOfTheRayDepth) {
    // Opaque enough at t = 1.5; walls behind at t = 2, 5 and 10. Kept while t <= 1.5 (1 + m).
    struct Row {
        double margin;
        int discardedPerPixel;
    };
    for (const Row row :
         {Row{0.0, 3}, Row{0.05, 3}, Row{0.4, 2}, Row{1.0, 2}, Row{2.5, 1}, Row{6.0, 0}}) {
        Scene s(walls(), orthographicDownZ());
        Scene::set(s.collect, "earlyDiscard", true);
        Scene::set(s.collect, "discardMargin", row.margin);
        s.render();
        Scene::set(s.collect, "cameraMoving", true);
        s.render();
        const Json stats = s.collect.statistics();
        EXPECT_EQ(stats["discardedFragments"], row.discardedPerPixel * 24 * 16)
            << "margin " << row.margin;
        EXPECT_EQ(stats["discardPixels"], row.discardedPerPixel ? 24 * 16 : 0)
            << "margin " << row.margin;
    }
}

TEST(EarlyDiscard, ErrorDuringMotionIsBounded) {
    // Five nested spheres at opacity 0.6, orbited 3 degrees a frame: each discarding frame is
    // compared with the full frame from the same camera.
    std::vector<std::shared_ptr<Mesh>> shells;
    for (int i = 0; i < 5; ++i) {
        auto m = std::make_shared<Mesh>(uvSphere({0.3 * i, 0, 0}, 1.0 + 0.2 * i, 48, 24));
        m->color = {0.2f + 0.15f * i, 0.5f, 0.8f - 0.15f * i};
        m->opacity = 0.6f;
        shells.push_back(m);
    }
    Camera camera;
    camera.from = {0, -1, 6};
    Scene efd(shells, camera), exact(shells, camera);
    Scene::set(efd.collect, "earlyDiscard", true);
    Scene::set(efd.collect, "discardMargin", 0.05);
    efd.collect.size().set({64, 64});
    exact.collect.size().set({64, 64});
    efd.render();
    Scene::set(efd.collect, "cameraMoving", true);
    double worstRmse = 0;
    std::uint64_t discarded = 0;
    for (int frame = 1; frame <= 6; ++frame) {
        camera.orbit(3.0, 0.0);
        efd.collect.camera().set(camera);
        exact.collect.camera().set(camera);
        const Image& a = efd.render();
        const Image& b = exact.render();
        double sum = 0;
        for (std::size_t i = 0; i < a.color.size(); ++i) {
            const glm::vec3 d = glm::vec3(a.color[i]) - glm::vec3(b.color[i]);
            sum += glm::dot(d, d) / 3.0;
        }
        worstRmse = std::max(worstRmse, std::sqrt(sum / double(a.color.size())));
        discarded += efd.collect.statistics()["discardedFragments"].get<std::uint64_t>();
    }
    std::printf("early discard: worst RMSE %.5f over 6 frames, %llu fragments discarded\n",
                worstRmse, static_cast<unsigned long long>(discarded));
    EXPECT_GT(discarded, 1000u);  // it did discard
    // Behind a pixel that is 0.99 opaque at most 1 % of the colour can hide; silhouettes that
    // moved by a pixel add a little more. Measured: see docs/early_discard.md.
    EXPECT_LT(worstRmse, 0.02);
}

// opaqueMeshes = fragments stores opaque meshes in the A-buffer (the paper's setup) instead of
// the depth pre-pass: the image must not change, only what is stored.
TEST(EarlyDiscard, OpaqueMeshesAsFragmentsGiveThePrePassImage) {
    auto scene = [] {
        return std::vector<std::shared_ptr<Mesh>>{wall(9.0, {0.9f, 0.2f, 0.1f}, 0.4f),
                                                  wall(6.0, {0.2f, 0.8f, 0.1f}, 1.0f),
                                                  wall(3.0, {0.1f, 0.2f, 0.9f}, 0.5f)};
    };
    Scene prePass(scene(), orthographicDownZ());
    const Image exact = prePass.render();
    EXPECT_EQ(prePass.compose.statistics()["fragments"], 24 * 16);  // only the wall in front
    Scene stored(scene(), orthographicDownZ());
    Scene::set(stored.collect, "opaqueMeshes", "fragments");
    const Image& image = stored.render();
    EXPECT_EQ(stored.compose.statistics()["fragments"], 3 * 24 * 16);  // everything
    EXPECT_EQ(stored.collect.statistics()["prePassMeshes"], 0);
    // A stored fragment keeps its colour in 8 bits a channel (docs/abuffer.md), the pre-pass in
    // floats: half a step, 0.5 / 255, is the most they can differ.
    for (std::size_t i = 0; i < exact.color.size(); ++i) {
        for (int k = 0; k < 4; ++k)
            ASSERT_NEAR(image.color[i][k], exact.color[i][k], 0.5 / 255 + 1e-6) << i;
    }
}

// With opaque meshes stored as fragments, early discarding drops everything behind them while
// the camera moves, and the image stays that of the still frame (nothing behind shows through).
TEST(EarlyDiscard, DiscardsBehindOpaqueFragments) {
    auto scene = [] {
        return std::vector<std::shared_ptr<Mesh>>{
            wall(9.0, {0.9f, 0.2f, 0.1f}, 0.4f), wall(8.0, {0.2f, 0.8f, 0.1f}, 1.0f),
            wall(5.0, {0.1f, 0.2f, 0.9f}, 0.5f), wall(2.0, {0.9f, 0.9f, 0.1f}, 0.5f)};
    };
    Scene s(scene(), orthographicDownZ());
    Scene::set(s.collect, "opaqueMeshes", "fragments");
    Scene::set(s.collect, "earlyDiscard", true);
    Scene::set(s.collect, "discardMargin", 0.05);
    const Image still = s.render();
    Scene::set(s.collect, "cameraMoving", true);
    const Image& moving = s.render();
    // Opaque at ray depth 2 (the opaque wall); the walls at 5 and 8 lie beyond 2 x 1.05.
    EXPECT_EQ(s.collect.statistics()["discardedFragments"], 2 * 24 * 16);
    EXPECT_EQ(s.compose.statistics()["fragments"], 2 * 24 * 16);
    for (std::size_t i = 0; i < still.color.size(); ++i) {
        for (int k = 0; k < 4; ++k)
            ASSERT_NEAR(moving.color[i][k], still.color[i][k], 1e-6) << i;
    }
}

}  // namespace
}  // namespace strata

namespace strata::test {
namespace {

// A shipped workspace at 96 x 96, one sample, its compositor's image captured.
struct ShippedScene {
    ProcessorFactory factory;
    Network network;
    Processor* collect = nullptr;
    ImageCapture* capture = nullptr;

    explicit ShippedScene(const std::string& workspace) {
        registerHybridModule(factory);
        Workspace::load(network, factory,
                        std::string(STRATA_SOURCE_DIR) + "/workspaces/" + workspace);
        collect = &network.get("collect");
        collect->property("size")->setJson(Json::array({96, 96}), "size");
        collect->property("samples")->setJson(1, "samples");
        capture = &network.emplace<ImageCapture>("capture");
        network.connect("compose.image", "capture.image");
    }
    const Image& render() {
        network.compile({"capture"}).run();
        return *capture->image;
    }
};

double rmse(const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        const glm::vec3 d = glm::vec3(a.color[i]) - glm::vec3(b.color[i]);
        sum += glm::dot(d, d) / 3.0;
    }
    return std::sqrt(sum / double(a.color.size()));
}

// Early discarding on the shipped scenes (issue 30): the still frame is the full frame bit
// for bit; while the camera orbits 3 degrees a frame, each discarding frame stays within a
// bound set from measurement of the full frame from the same camera, and enough fragments are
// discarded to matter.
TEST(EarlyDiscard, OnTheShippedScenes) {
    // Measured on llvmpipe at 96 x 96: protein worst RMSE 0.0212, 10.8 % of the fragments
    // discarded; vessel_flow 0.0027 and 3.6 %. (The heart discards 0.7 %, heart_tubes none: too
    // little is opaque enough in them for discarding to matter, so they are not checked here.)
    const struct {
        const char* workspace;
        double rmseBound;     // about twice the worst measured
        double discardShare;  // of the fragments, at least (about half the measured)
    } scenes[] = {{"protein.json", 0.045, 0.05}, {"vessel_flow.json", 0.006, 0.015}};
    for (const auto& scene : scenes) {
        SCOPED_TRACE(scene.workspace);
        ShippedScene efd(scene.workspace), exact(scene.workspace);
        efd.collect->property("earlyDiscard")->setJson(true, "earlyDiscard");
        const Image still = efd.render();
        EXPECT_EQ(still.color, exact.render().color) << "a still frame must be the full frame";
        efd.collect->property("cameraMoving")->setJson(true, "cameraMoving");
        Camera camera = static_cast<CameraProperty*>(efd.collect->property("camera"))->get();
        double worst = 0;
        double discarded = 0, stored = 0;
        for (int frame = 1; frame <= 4; ++frame) {
            camera.orbit(3.0, 0.0);
            const Json c = PropertyTraits<Camera>::toJson(camera);
            efd.collect->property("camera")->setJson(c, "camera");
            exact.collect->property("camera")->setJson(c, "camera");
            worst = std::max(worst, rmse(efd.render(), exact.render()));
            const Json stats = efd.collect->statistics();
            discarded += stats.value("discardedFragments", 0.0);
            stored += stats.value("fragments", 0.0);
        }
        const double share = discarded / std::max(1.0, discarded + stored);
        std::printf("%s: worst RMSE %.5f over 4 moving frames, %.1f %% of fragments discarded\n",
                    scene.workspace, worst, 100.0 * share);
        EXPECT_LT(worst, scene.rmseBound);
        EXPECT_GT(share, scene.discardShare);
    }
}

}  // namespace
}  // namespace strata::test
