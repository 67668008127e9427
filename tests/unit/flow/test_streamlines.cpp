// Stream lines (adaptive RK4 in world space) against exact circles and straight lines, their stop
// rules, the seeding, and the tubes swept along them (closed, untwisted, coloured by speed).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "algorithm/streamlines.h"
#include "core/logging.h"
#include "flow_test_support.h"
#include "processors/flow/stream_tubes.h"

namespace strata {
namespace {

using test::makeScalarVolume;
using test::makeVectorVolume;

// Solid-body rotation about the z axis through world (16, 16) on a grid with spacing 1.
std::shared_ptr<Volume> rotation() {
    return makeVectorVolume({33, 33, 5},
                            [](glm::dvec3 p) { return glm::dvec3(-(p.y - 16), p.x - 16, 0); });
}

double worstRadiusError(const Streamline& line, double r) {
    double worst = 0;
    for (const glm::dvec3& p : line.points) {
        worst = std::max(worst, std::abs(glm::length(glm::dvec2(p) - glm::dvec2(16, 16)) - r));
    }
    return worst;
}

TEST(Streamlines, AdaptiveRk4FollowsTheExactCircle) {
    const VectorField field(*rotation());
    StreamlineParameters params;
    params.maxLength = 2 * std::numbers::pi * 8;  // one full turn at r = 8
    params.tolerance = 1e-6;
    params.minStep = 1e-3;
    params.maxStep = 8.0;  // let the tolerance, not the step limit, decide
    const Streamline line =
        traceStreamline(field, params, {24, 16, 2}, StreamlineDirection::Forward);
    EXPECT_EQ(line.forwardStop, StreamlineStop::Length);
    EXPECT_NEAR(line.length, params.maxLength, 1e-9);  // the last step is cut to end exactly
    // Tens of steps of local error <= 1e-6 each: the turn closes within 1e-4 (trilinear
    // interpolation of a linear field is exact, so this is the integrator alone).
    EXPECT_LT(worstRadiusError(line, 8.0), 1e-4);
    EXPECT_LT(glm::length(line.points.back() - glm::dvec3(24, 16, 2)), 1e-4);
    // Speeds along the line are |v| = r.
    for (double s : line.speeds)
        EXPECT_NEAR(s, 8.0, 1e-3);

    // A looser tolerance takes fewer steps and is less accurate, but still within it per step.
    params.tolerance = 1e-3;
    const Streamline loose =
        traceStreamline(field, params, {24, 16, 2}, StreamlineDirection::Forward);
    EXPECT_LT(loose.points.size(), line.points.size());
    EXPECT_GT(worstRadiusError(loose, 8.0), worstRadiusError(line, 8.0));
    EXPECT_LT(worstRadiusError(loose, 8.0), 0.05);
}

TEST(Streamlines, BothDirectionsMeetAtTheSeed) {
    const VectorField field(*rotation());
    StreamlineParameters params;
    params.maxLength = 10;
    const Streamline line = traceStreamline(field, params, {24, 16, 2}, StreamlineDirection::Both);
    ASSERT_GT(line.seedIndex, 0u);
    EXPECT_EQ(line.points[line.seedIndex], glm::dvec3(24, 16, 2));
    EXPECT_NEAR(line.length, 20.0, 1e-9);
    // Backward points come first: the one before the seed is clockwise (y < 16).
    EXPECT_LT(line.points[line.seedIndex - 1].y, 16.0);
    EXPECT_GT(line.points[line.seedIndex + 1].y, 16.0);
}

TEST(Streamlines, StopRules) {
    // Uniform flow along +x: a forward line ends within minStep of the border x = 9.
    const VectorField uniform(
        *makeVectorVolume({10, 4, 4}, [](glm::dvec3) { return glm::dvec3(3, 0, 0); }));
    StreamlineParameters params;
    params.maxLength = 100;
    params.minStep = 1e-3;
    Streamline line = traceStreamline(uniform, params, {2, 1.5, 1.5}, StreamlineDirection::Forward);
    EXPECT_EQ(line.forwardStop, StreamlineStop::Domain);
    EXPECT_GT(line.points.back().x, 9.0 - params.minStep);
    EXPECT_LE(line.points.back().x, 9.0 + VectorField::kDomainSlack);
    EXPECT_NEAR(line.length, line.points.back().x - 2.0, 1e-9);

    // Flow slowing to zero at x = 5: with minSpeed 0.5 the line stalls just before x = 4.5.
    const VectorField slowing(*makeVectorVolume(
        {10, 4, 4}, [](glm::dvec3 p) { return glm::dvec3(std::max(0.0, 5.0 - p.x), 0, 0); }));
    params.minSpeed = 0.5;
    line = traceStreamline(slowing, params, {1, 1.5, 1.5}, StreamlineDirection::Forward);
    EXPECT_EQ(line.forwardStop, StreamlineStop::Stall);
    EXPECT_GT(line.points.back().x, 4.5 - 2 * params.minStep);
    EXPECT_LT(line.points.back().x, 4.5);
    for (double s : line.speeds)
        EXPECT_GT(s, 0.5 - 1e-9);

    // The safety net.
    params.minSpeed = 0;
    params.maxSteps = 3;
    line = traceStreamline(uniform, params, {1, 1.5, 1.5}, StreamlineDirection::Forward);
    EXPECT_EQ(line.forwardStop, StreamlineStop::MaxSteps);
    EXPECT_EQ(line.points.size(), 4u);  // the seed and three steps

    // A seed outside gives no line; a seed in still flow gives just the seed.
    EXPECT_TRUE(
        traceStreamline(uniform, params, {-3, 0, 0}, StreamlineDirection::Both).points.empty());
    params.minSpeed = 0.5;
    EXPECT_EQ(traceStreamline(slowing, params, {7, 1, 1}, StreamlineDirection::Both).points.size(),
              1u);
}

TEST(Streamlines, ZeroNanAndHugeVectorsEndLinesCleanly) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    // Flow along +x with huge magnitudes and a wall of NaN voxels at x = 5 and 6. NaN vectors
    // count as zero, so the interpolated flow is exactly 0 on [5, 6] and the line stalls there.
    // (A single NaN voxel would stop nothing: trilinear flow is zero only on its plane.)
    const VectorField field(*makeVectorVolume({10, 4, 4}, [&](glm::dvec3 p) {
        return p.x == 5 || p.x == 6 ? glm::dvec3(nan, 0, 0) : glm::dvec3(1e30, 0, 0);
    }));
    StreamlineParameters params;
    params.maxLength = 100;
    const Streamline line =
        traceStreamline(field, params, {1, 1.5, 1.5}, StreamlineDirection::Forward);
    EXPECT_EQ(line.forwardStop, StreamlineStop::Stall);
    EXPECT_LT(line.points.back().x, 5.0);
    EXPECT_GT(line.points.back().x, 5.0 - params.minStep);
    for (std::size_t i = 0; i < line.points.size(); ++i) {
        ASSERT_TRUE(std::isfinite(line.points[i].x) && std::isfinite(line.speeds[i])) << i;
    }
    EXPECT_NEAR(line.speeds.front(), 1e30, 1e24);  // float input: relative 6e-8
}

TEST(Seeding, MaskSeedsAreReproducibleAndInsideTheFlow) {
    // Flow only where x < 8 (of 0..15): the mask is half the box.
    const VectorField field(*makeVectorVolume(
        {16, 8, 8}, [](glm::dvec3 p) { return p.x < 8 ? glm::dvec3(0, 1, 0) : glm::dvec3(0.0); }));
    SplitMix64 a(5), b(5), c(6);
    const auto seeds = seedsInMask(field, 400, 0.0, a, "T");
    ASSERT_EQ(seeds.size(), 400u);
    EXPECT_EQ(seeds, seedsInMask(field, 400, 0.0, b, "T"));
    EXPECT_NE(seeds, seedsInMask(field, 400, 0.0, c, "T"));
    double meanX = 0;
    for (const glm::dvec3& s : seeds) {
        ASSERT_GT(glm::length(field.sampleWorld(field.worldToIndex(s))), 0.0);
        meanX += s.x / 400;
    }
    // Uniform over x in [0, 8) (speed falls linearly from voxel 7 to 8, so the seeds reach
    // into [7, 8)): mean about 3.8; standard error 2.2 / sqrt(400) = 0.11, bound 5 sigma.
    EXPECT_NEAR(meanX, 3.8, 0.55);

    SplitMix64 d(1);
    try {
        seedsInMask(field, 10, 5.0, d, "StreamTubes");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "StreamTubes: no voxel is faster than minSpeed 5 (top speed 1)");
    }
}

TEST(Seeding, PlaneSeedsLieOnThePlaneInsideTheVolume) {
    const VectorField field(*makeVectorVolume(
        {10, 10, 10}, [](glm::dvec3) { return glm::dvec3(0, 0, 1); }, glm::dvec3(0.5),
        glm::dvec3(100, 0, 0)));
    SplitMix64 rng(2);
    const glm::dvec3 point(102, 2, 2), normal(1, 1, 0);
    const auto seeds = seedsOnPlane(field, point, normal, 300, 0.0, rng, "T");
    ASSERT_EQ(seeds.size(), 300u);
    for (const glm::dvec3& s : seeds) {
        EXPECT_NEAR(glm::dot(s - point, glm::normalize(normal)), 0.0, 1e-12);
        EXPECT_TRUE(field.contains(field.worldToIndex(s)));
    }
    try {
        seedsOnPlane(field, {0, 0, 0}, {1, 0, 0}, 10, 0.0, rng, "StreamTubes");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "StreamTubes: the seed plane through (0, 0, 0) with normal (1, 0, 0) "
                     "does not cut the volume");
    }
    try {
        seedsOnPlane(field, point, {0, 0, 0}, 10, 0.0, rng, "StreamTubes");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "StreamTubes: the seed plane's normal is zero");
    }
}

Streamline polyline(std::vector<glm::dvec3> points, double speed = 1.0) {
    Streamline line;
    line.speeds.assign(points.size(), speed);
    line.points = std::move(points);
    return line;
}

TEST(Tubes, StraightTubeIsAClosedPrismOfTheRightSize) {
    TubeParameters params;
    params.radius = 0.5;
    params.sides = 6;
    const Mesh mesh = sweepTubes({polyline({{0, 0, 0}, {4, 0, 0}, {10, 0, 0}})}, params,
                                 [](double) { return glm::vec4(1, 0, 0, 1); });
    mesh.validate("test");
    const test::EdgeCounts edges = test::countEdges(mesh);
    EXPECT_EQ(edges.notShared, 0u);
    EXPECT_EQ(edges.notOpposite, 0u);  // consistently oriented
    EXPECT_EQ(edges.degenerate, 0u);
    // A hexagonal prism: cross-section (n/2) r^2 sin(2 pi / n), times the length 10. float
    // positions round at 1e-7 relative.
    const auto [area, volume] = test::areaAndVolume(mesh);
    const double section = 3.0 * 0.25 * std::sin(2 * std::numbers::pi / 6);
    EXPECT_NEAR(volume, section * 10.0, 1e-5);              // positive: the normals point out
    EXPECT_NEAR(area, 2 * section + 6 * 0.5 * 10.0, 1e-5);  // side of a hexagon = r
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const glm::dvec3 p(mesh.positions[i]);
        EXPECT_NEAR(glm::length(mesh.normals[i]), 1.0, 1e-6);
        if (std::abs(mesh.normals[i].x) < 0.5) {  // a side vertex: radial normal
            EXPECT_NEAR(glm::length(glm::dvec2(p.y, p.z)), 0.5, 1e-6);
            EXPECT_GT(glm::dot(glm::dvec3(mesh.normals[i]), glm::dvec3(0, p.y, p.z)), 0.0);
        }
    }
    // Without caps: open at both ends (each end ring's edges belong to one triangle).
    params.caps = false;
    const Mesh open = sweepTubes({polyline({{0, 0, 0}, {10, 0, 0}})}, params,
                                 [](double) { return glm::vec4(1); });
    EXPECT_EQ(test::countEdges(open).notShared, 12u);
}

TEST(Tubes, PlanarCurveDoesNotTwist) {
    // A quarter circle in the xy plane: a rotation-minimising frame that starts perpendicular
    // to the plane stays perpendicular, so vertex 0 of every ring sits at z = +-r.
    std::vector<glm::dvec3> arc;
    for (int i = 0; i <= 40; ++i) {
        const double a = 0.5 * std::numbers::pi * i / 40;
        arc.emplace_back(5 * std::cos(a), 5 * std::sin(a), 0);
    }
    TubeParameters params;
    params.radius = 0.2;
    params.sides = 8;
    params.caps = false;
    const Mesh mesh = sweepTubes({polyline(arc)}, params, [](double) { return glm::vec4(1); });
    ASSERT_EQ(mesh.positions.size(), 41u * 8u);
    for (int i = 0; i <= 40; ++i) {
        EXPECT_NEAR(std::abs(mesh.positions[static_cast<std::size_t>(i) * 8].z), 0.2, 1e-6)
            << "ring " << i;
    }
}

TEST(Tubes, ColoursAndScalarsFollowTheSpeed) {
    Streamline line = polyline({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}});
    line.speeds = {0.0, 0.5, 1.0};
    TubeParameters params;
    params.sides = 4;
    const auto ramp = [](double s) { return glm::vec4(float(s), 0, 1 - float(s), 1); };
    const Mesh mesh = sweepTubes({line}, params, ramp);
    ASSERT_EQ(mesh.colors.size(), mesh.positions.size());
    ASSERT_EQ(mesh.scalars.size(), mesh.positions.size());
    for (std::size_t i = 0; i < 12; ++i) {  // three rings of four
        const double speed = line.speeds[i / 4];
        EXPECT_EQ(mesh.scalars[i], float(speed));
        EXPECT_EQ(mesh.colors[i], ramp(speed));
    }
    // Lines of one point (or repeated points) give no tube.
    EXPECT_TRUE(sweepTubes({polyline({{1, 1, 1}}), polyline({{1, 1, 1}, {1, 1, 1}})}, params, ramp)
                    .triangles.empty());
}

// The processor in a network.
struct TubeNetwork {
    Network network;
    test::VolumeInput* input;
    StreamTubes* tubes;
    test::Capture<Mesh>* capture;
    TubeNetwork() {
        input = &network.emplace<test::VolumeInput>("flow");
        tubes = &network.emplace<StreamTubes>("tubes");
        capture = &network.emplace<test::Capture<Mesh>>("capture");
        network.connect("flow.volume", "tubes.vectors");
        network.connect("tubes.mesh", "capture.input");
    }
    const Mesh& run() {
        network.compile().run();
        return *capture->data;
    }
};

TEST(StreamTubesProcessor, ReproducibleColouredTubes) {
    TubeNetwork net;
    net.input->set(rotation());
    net.tubes->property("seeds")->setJson(20, "t");
    net.tubes->property("maxLength")->setJson(6.0, "t");
    net.tubes->property("colorMap")
        ->setJson(Json{{"range", {0, 20}}, {"points", {{0, 0, 0, 1, 1}, {20, 1, 0, 0, 1}}}}, "t");
    const Mesh first = net.run();
    first.validate("test");
    EXPECT_FALSE(first.triangles.empty());
    EXPECT_EQ(first.colors.size(), first.positions.size());
    EXPECT_EQ(test::countEdges(first).notShared, 0u);  // capped tubes are closed
    EXPECT_EQ(net.tubes->statistics()["seedsPlaced"], 20);
    // Colour = map(speed): speed s is the distance from the axis for this field.
    for (std::size_t i = 0; i < first.colors.size(); ++i) {
        EXPECT_NEAR(first.colors[i].r, first.scalars[i] / 20.0f, 1e-6);
    }
    // Same seed, same tubes; another seed, others.
    net.tubes->property("radius")->setJson(0.31, "t");
    net.tubes->property("radius")->setJson(0.3, "t");
    EXPECT_EQ(net.run().positions, first.positions);
    net.tubes->property("seed")->setJson(2, "t");
    EXPECT_NE(net.run().positions, first.positions);
}

TEST(StreamTubesProcessor, PlaneSeedingAndErrors) {
    TubeNetwork net;
    net.input->set(rotation());
    net.tubes->property("seeding")->setJson("plane", "t");
    net.tubes->property("planePoint")->setJson(Json::array({16, 16, 2}), "t");
    net.tubes->property("planeNormal")->setJson(Json::array({0, 1, 0}), "t");
    net.tubes->property("seeds")->setJson(10, "t");
    net.tubes->property("direction")->setJson("forward", "t");
    EXPECT_FALSE(net.run().triangles.empty());

    net.tubes->property("planePoint")->setJson(Json::array({0, 100, 0}), "t");
    try {
        net.run();
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("StreamTubes: the seed plane through (0, 100, 0) with "
                                             "normal (0, 1, 0) does not cut the volume"),
                  std::string::npos)
            << e.what();
    }
    net.input->set(makeScalarVolume({4, 4, 4}, [](glm::dvec3) { return 1.0; }));
    try {
        net.run();
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(
            std::string(e.what()).find("StreamTubes: vectors 'test' has 1 components, expected 3"),
            std::string::npos)
            << e.what();
    }
}

// Colouring by another volume (wall shear stress in the vessel scene): the mesh scalar and the
// colours come from the `scalars` volume at each line point, not from the speed.
TEST(StreamTubesProcessor, ColouredByAScalarVolume) {
    TubeNetwork net;
    net.input->set(rotation());
    auto& scalars = net.network.emplace<test::VolumeInput>("stress");
    net.network.connect("stress.volume", "tubes.scalars");
    // Linear in z, so trilinear interpolation is exact and a line (at constant z: the rotation
    // is about z) has one value; a ring vertex lies within the radius of its line's z.
    scalars.set(makeScalarVolume({33, 33, 5}, [](glm::dvec3 p) { return 10.0 * p.z + 3.0; }));
    const double radius = 1e-3;
    net.tubes->property("radius")->setJson(radius, "t");
    net.tubes->property("seeds")->setJson(20, "t");
    net.tubes->property("maxLength")->setJson(6.0, "t");
    net.tubes->property("colorMap")
        ->setJson(Json{{"range", {0, 50}}, {"points", {{0, 0, 0, 1, 1}, {50, 1, 0, 0, 1}}}}, "t");
    const Mesh mesh = net.run();
    ASSERT_FALSE(mesh.triangles.empty());
    ASSERT_EQ(mesh.scalars.size(), mesh.positions.size());
    double lowest = 1e30, highest = -1e30;
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        EXPECT_NEAR(mesh.scalars[i], 10.0 * mesh.positions[i].z + 3.0, 10.0 * radius + 1e-4) << i;
        EXPECT_NEAR(mesh.colors[i].r, mesh.scalars[i] / 50.0f, 1e-6);
        lowest = std::min(lowest, double(mesh.scalars[i]));
        highest = std::max(highest, double(mesh.scalars[i]));
    }
    EXPECT_GT(highest - lowest, 5.0);  // seeds at several heights: not one constant
    EXPECT_EQ(net.tubes->statistics()["colouredBy"], "test");
    EXPECT_EQ(net.tubes->statistics()["pointsWithoutScalar"], 0);

    // NaN where x < 16 (outside the data of a resampled grid): those points take the nearest
    // finite value along their line, and are counted; a line wholly there is grey with a NaN
    // scalar (the lines are 12 long at most, so some of the 20 stay in x < 16).
    scalars.set(makeScalarVolume({33, 33, 5}, [](glm::dvec3 p) {
        return p.x < 16 ? std::numeric_limits<double>::quiet_NaN() : 10.0 * p.z + 3.0;
    }));
    const Mesh partial = net.run();
    std::size_t grey = 0, coloured = 0;
    for (std::size_t i = 0; i < partial.positions.size(); ++i) {
        if (std::isnan(partial.scalars[i])) {
            ++grey;
            EXPECT_EQ(partial.colors[i], glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
            continue;
        }
        ++coloured;
        EXPECT_NEAR(partial.scalars[i], 10.0 * partial.positions[i].z + 3.0, 10.0 * radius + 1e-4);
        EXPECT_NEAR(partial.colors[i].r, partial.scalars[i] / 50.0f, 1e-6);
    }
    EXPECT_GT(grey, 0u);
    EXPECT_GT(coloured, 0u);
    EXPECT_GT(net.tubes->statistics()["pointsWithoutScalar"].get<int>(), 0);

    scalars.set(rotation());
    try {
        net.run();
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(
            std::string(e.what()).find("StreamTubes: scalars 'test' has 3 components, expected 1"),
            std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace strata
