// The double-precision LIC reference (modules/algorithm/lic.h) against closed forms: exact
// circles of a solid-body rotation (integrator error and its order of convergence), the 1D
// box and Hann filters of the noise along a uniform flow, and defined, finite output for zero
// vectors, critical points, flow leaving the domain, NaN/Inf vectors and huge magnitudes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "flow_test_support.h"

namespace strata {
namespace {

using test::makeScalarVolume;
using test::makeVectorVolume;

// A white-noise volume of the given size as a Volume.
std::shared_ptr<Volume> noiseVolume(glm::ivec3 dims, std::uint64_t seed = 3) {
    const NoiseGrid g = whiteNoise(dims, seed);
    return makeScalarVolume(
        dims, [&](glm::dvec3 p) { return g.values[g.index(int(p.x), int(p.y), int(p.z))]; });
}

float floatAt(const Volume& v, int x, int y, int z, int c) {
    return float(v.value(x, y, z, c));
}

// Solid-body rotation about the z axis through (16, 16): v = (-(y - 16), x - 16, 0). It is
// linear, so trilinear interpolation reproduces it exactly and the only error is the
// integrator's.
std::shared_ptr<Volume> rotation(glm::ivec3 dims = {33, 33, 5}) {
    return makeVectorVolume(dims,
                            [](glm::dvec3 p) { return glm::dvec3(-(p.y - 16), p.x - 16, 0); });
}

double endPointError(const VectorField& field, LicIntegrator integrator, bool normalize, double h,
                     double arc) {
    LicParameters params;
    params.integrator = integrator;
    params.normalize = normalize;
    params.stepLength = h;
    params.steps = static_cast<int>(std::lround(arc / h));
    const double r = 8.0;
    const LicTrace trace = licTrace(field, params, {16 + r, 16, 2}, 1);
    EXPECT_EQ(trace.points.size(), static_cast<std::size_t>(params.steps));
    EXPECT_EQ(trace.stop, LicStop::Length);
    // Normalised: unit speed in voxels, so the angle is arc / r. Not normalised: w = v / |v|max
    // with |v|max = 16 sqrt(2) at the corners, so the angle is arc / (16 sqrt(2)).
    const double angle = normalize ? arc / r : arc / (16.0 * std::sqrt(2.0));
    const glm::dvec3 exact(16 + r * std::cos(angle), 16 + r * std::sin(angle), 2);
    return glm::length(trace.points.back() - exact);
}

struct OrderCase {
    const char* name;
    LicIntegrator integrator;
    bool normalize;
    double order;
    double tolerance;
};

class LicConvergence : public ::testing::TestWithParam<OrderCase> {};

TEST_P(LicConvergence, EndPointErrorOnExactCirclesHasTheIntegratorsOrder) {
    const OrderCase& c = GetParam();
    const VectorField field(*rotation());
    // Arc 8 voxels (one radian at r = 8 when normalised); steps 1, 1/2, 1/4, 1/8 voxel.
    std::vector<double> errors;
    for (double h : {1.0, 0.5, 0.25, 0.125})
        errors.push_back(endPointError(field, c.integrator, c.normalize, h, 8.0));
    std::printf("[ %s ] end-point errors for h = 1, 1/2, 1/4, 1/8: %.3g %.3g %.3g %.3g; orders",
                c.name, errors[0], errors[1], errors[2], errors[3]);
    for (std::size_t i = 0; i + 1 < errors.size(); ++i)
        std::printf(" %.3f", std::log2(errors[i] / errors[i + 1]));
    std::printf("\n");
    for (std::size_t i = 0; i + 1 < errors.size(); ++i) {
        const double observed = std::log2(errors[i] / errors[i + 1]);
        // Euler's global error is O(h), RK4's O(h^4); the asymptotic constant is reached from
        // h = 1 on here, so each halving must show the order within the stated tolerance.
        EXPECT_NEAR(observed, c.order, c.tolerance)
            << "h = " << std::ldexp(1.0, -static_cast<int>(i)) << ": errors " << errors[i] << " -> "
            << errors[i + 1];
    }
    // And the errors are small in absolute terms (the circle is resolved).
    EXPECT_LT(errors.back(), c.integrator == LicIntegrator::Rk4 ? 1e-6 : 0.1);
}

INSTANTIATE_TEST_SUITE_P(
    Integrators, LicConvergence,
    ::testing::Values(OrderCase{"EulerNormalized", LicIntegrator::Euler, true, 1.0, 0.1},
                      OrderCase{"Rk4Normalized", LicIntegrator::Rk4, true, 4.0, 0.3},
                      OrderCase{"EulerUnnormalized", LicIntegrator::Euler, false, 1.0, 0.1},
                      OrderCase{"Rk4Unnormalized", LicIntegrator::Rk4, false, 4.0, 0.3}),
    [](const auto& row) { return std::string(row.param.name); });

// The expected LIC of a uniform flow along +x with unit steps: the 1D filter of the noise grid
// along x, truncated at the domain and renormalised by the weights of the samples taken.
double filteredAlongX(const Volume& noise, int x, int y, int z, int steps, LicKernel kernel,
                      int stride = 1) {
    double sum = 0, weights = 0;
    const int last = (noise.dimensions.x - 1) / stride;
    for (int s = -steps; s <= steps; ++s) {
        if (x + s < 0 || x + s > last)
            continue;
        const double w = licKernelWeight(kernel, std::abs(s), steps);
        sum += w * noise.value((x + s) * stride, y * stride, z * stride);
        weights += w;
    }
    return sum / weights;
}

struct UniformCase {
    const char* name;
    LicIntegrator integrator;
    LicKernel kernel;
};

class LicUniform : public ::testing::TestWithParam<UniformCase> {};

TEST_P(LicUniform, EqualsTheOneDimensionalFilterOfTheNoise) {
    const auto vectors =
        makeVectorVolume({16, 6, 5}, [](glm::dvec3) { return glm::dvec3(2.5, 0, 0); });
    const auto noise = noiseVolume({16, 6, 5});
    LicParameters params;
    params.integrator = GetParam().integrator;
    params.kernel = GetParam().kernel;
    params.stepLength = 1.0;
    params.steps = 4;
    const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    for (int z = 0; z < 5; ++z) {
        for (int y = 0; y < 6; ++y) {
            for (int x = 0; x < 16; ++x) {
                const double expected = filteredAlongX(*noise, x, y, z, 4, params.kernel);
                // Sample positions are exact integers, so only the float output rounds.
                ASSERT_NEAR(lic->value(x, y, z, 0), expected, 1e-6) << x << " " << y << " " << z;
                ASSERT_FLOAT_EQ(floatAt(*lic, x, y, z, 1), 2.5f);
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(
    Kernels, LicUniform,
    ::testing::Values(UniformCase{"EulerBox", LicIntegrator::Euler, LicKernel::Box},
                      UniformCase{"Rk4Box", LicIntegrator::Rk4, LicKernel::Box},
                      UniformCase{"EulerHann", LicIntegrator::Euler, LicKernel::Hann},
                      UniformCase{"Rk4Hann", LicIntegrator::Rk4, LicKernel::Hann}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(LicReference, DiagonalFlowFiltersAlongTheDiagonal) {
    const auto vectors =
        makeVectorVolume({12, 12, 3}, [](glm::dvec3) { return glm::dvec3(1, 1, 0); });
    const auto noise = noiseVolume({12, 12, 3});
    LicParameters params;
    params.stepLength = std::sqrt(2.0);  // one voxel diagonal: every sample on a grid point
    params.steps = 3;
    const VectorField field(*vectors);
    const LicNoiseField noiseField(*noise);
    for (int y = 0; y < 12; ++y) {
        for (int x = 0; x < 12; ++x) {
            double sum = 0;
            int count = 0;
            for (int s = -3; s <= 3; ++s) {
                if (x + s < 0 || x + s > 11 || y + s < 0 || y + s > 11)
                    continue;
                sum += noise->value(x + s, y + s, 1);
                ++count;
            }
            // Positions carry rounding of about 1e-15 voxels from the normalised diagonal.
            ASSERT_NEAR(licAt(field, noiseField, params, {x, y, 1}).intensity, sum / count, 1e-12)
                << x << " " << y;
        }
    }
}

TEST(LicReference, NoiseIsSampledInTheVectorVolumesNormalisedBox) {
    // Vectors 9^3 (8 cells per axis), noise 17^3 (16 cells): vector index p is noise index 2p,
    // whatever the noise volume's own spacing and origin.
    const auto vectors = makeVectorVolume(
        {9, 9, 9}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); }, glm::dvec3(0.7),
        glm::dvec3(5, 6, 7));
    const NoiseGrid g = whiteNoise({17, 17, 17}, 9);
    const auto noise = makeScalarVolume(
        {17, 17, 17}, [&](glm::dvec3 p) { return g.values[g.index(int(p.x), int(p.y), int(p.z))]; },
        glm::dvec3(123.0), glm::dvec3(-40.0));
    LicParameters params;
    params.stepLength = 1.0;
    params.steps = 2;
    const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    for (int z = 0; z < 9; ++z) {
        for (int y = 0; y < 9; ++y) {
            for (int x = 0; x < 9; ++x) {
                ASSERT_NEAR(lic->value(x, y, z, 0),
                            filteredAlongX(*noise, x, y, z, 2, LicKernel::Box, 2), 1e-6)
                    << x << " " << y << " " << z;
            }
        }
    }
    // The output keeps the vector volume's frame.
    EXPECT_EQ(lic->origin, vectors->origin);
    EXPECT_EQ(lic->spacing, vectors->spacing);
    EXPECT_EQ(lic->components, 2);
}

TEST(LicReference, OutputResolutionScalesOverTheSameBox) {
    const auto vectors = makeVectorVolume(
        {9, 5, 3}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); }, glm::dvec3(2.0, 1.0, 0.5),
        glm::dvec3(1, 2, 3));
    const glm::ivec3 dims = licOutputDimensions(vectors->dimensions, 2.0);
    EXPECT_EQ(dims, glm::ivec3(17, 9, 5));
    const Volume frame = licOutputFrame(*vectors, dims);
    EXPECT_EQ(frame.spacing, glm::dvec3(1.0, 0.5, 0.25));
    EXPECT_EQ(frame.origin, vectors->origin);
    EXPECT_EQ(frame.worldBounds().max, vectors->worldBounds().max);
    EXPECT_EQ(licOutputToVectorIndex({16, 8, 4}, dims, vectors->dimensions), glm::dvec3(8, 4, 2));
}

TEST(LicReference, HannWeights) {
    EXPECT_EQ(licKernelWeight(LicKernel::Hann, 0, 9), 1.0);
    EXPECT_NEAR(licKernelWeight(LicKernel::Hann, 5, 9), 0.5, 1e-15);  // cos(pi/2) = 0
    EXPECT_GT(licKernelWeight(LicKernel::Hann, 9, 9), 0.0);           // positive at the ends
    EXPECT_EQ(licKernelWeight(LicKernel::Box, 7, 9), 1.0);
}

// Every voxel of a LIC volume is finite.
void expectAllFinite(const Volume& lic) {
    for (int z = 0; z < lic.dimensions.z; ++z) {
        for (int y = 0; y < lic.dimensions.y; ++y) {
            for (int x = 0; x < lic.dimensions.x; ++x) {
                for (int c = 0; c < 2; ++c) {
                    ASSERT_TRUE(std::isfinite(lic.value(x, y, z, c)))
                        << x << " " << y << " " << z << " c" << c;
                }
            }
        }
    }
    EXPECT_EQ(lic.nonFiniteCount, 0u);
}

TEST(LicReference, ZeroVectorsGiveAnEmptyVolume) {
    const auto vectors = makeVectorVolume({6, 6, 6}, [](glm::dvec3) { return glm::dvec3(0.0); });
    const auto lic = licVolumeReference(*vectors, *noiseVolume({6, 6, 6}), {}, vectors->dimensions);
    expectAllFinite(*lic);
    EXPECT_EQ(lic->valueRange, glm::dvec2(0.0, 0.0));  // intensity 0 and speed 0 everywhere
}

TEST(LicReference, CriticalPointIsEmptyAndItsNeighboursAreDefined) {
    const auto vectors = rotation({33, 33, 3});
    const auto noise = noiseVolume({33, 33, 3});
    LicParameters params;
    params.steps = 30;
    const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    expectAllFinite(*lic);
    EXPECT_EQ(lic->value(16, 16, 1, 0), 0.0);  // v = 0 at the centre: empty
    EXPECT_EQ(lic->value(16, 16, 1, 1), 0.0);
    // One voxel away the streamline is a circle of radius 1 around the critical point: the
    // traces go around it (several turns with 30 steps of 0.5), never into it.
    const VectorField field(*vectors);
    const LicTrace trace = licTrace(field, params, {17, 16, 1}, 1);
    EXPECT_EQ(trace.stop, LicStop::Length);
    // RK4 on a circle shrinks the radius by a factor 1 - (h/r)^6 / 144 per step: 30 steps of
    // h/r = 0.5 lose about 0.2 %.
    for (const glm::dvec3& p : trace.points)
        EXPECT_NEAR(glm::length(glm::dvec2(p) - glm::dvec2(16, 16)), 1.0, 5e-3);
    const double intensity = lic->value(17, 16, 1, 0);
    EXPECT_GT(intensity, 0.0);
    EXPECT_LT(intensity, 1.0);
}

TEST(LicReference, FlowLeavingTheDomainStopsTheTraceAtTheBorder) {
    // A source: v = p - centre points out of the box everywhere.
    const auto vectors =
        makeVectorVolume({9, 9, 9}, [](glm::dvec3 p) { return p - glm::dvec3(4); });
    LicParameters params;
    params.stepLength = 1.0;
    params.steps = 10;
    const VectorField field(*vectors);
    // From (6, 4, 4) forward: 7, 8, then 9 would be outside: two steps, stopped by the domain.
    const LicTrace forward = licTrace(field, params, {6, 4, 4}, 1);
    ASSERT_EQ(forward.points.size(), 2u);
    EXPECT_EQ(forward.stop, LicStop::Domain);
    EXPECT_NEAR(forward.points.back().x, 8.0, 1e-12);
    // Backward runs into the source at the centre, where v = 0: a stall.
    const LicTrace backward = licTrace(field, params, {6, 4, 4}, -1);
    EXPECT_EQ(backward.stop, LicStop::Stall);
    expectAllFinite(
        *licVolumeReference(*vectors, *noiseVolume({9, 9, 9}), params, vectors->dimensions));
}

TEST(LicReference, NonFiniteVectorsBehaveExactlyLikeZeroVectors) {
    // Two bad voxels in a uniform oblique flow, one with a finite component beside the bad one.
    const auto flow = [](glm::dvec3 p, double bad) {
        if (p.x == 5 && p.y == 4)
            return glm::dvec3(bad, 0, 0);
        if (p.x == 2 && p.y == 6)
            return glm::dvec3(0, bad, 1);
        return glm::dvec3(1, 0.3, 0);
    };
    const auto noise = noiseVolume({10, 10, 3});
    LicParameters params;
    params.steps = 8;
    for (double bad :
         {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()}) {
        const auto vectors =
            makeVectorVolume({10, 10, 3}, [&](glm::dvec3 p) { return flow(p, bad); });
        ASSERT_EQ(vectors->nonFiniteCount, 6u);  // two voxels on each of the 3 slices
        const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
        expectAllFinite(*lic);
        const auto zeroed = makeVectorVolume({10, 10, 3}, [&](glm::dvec3 p) {
            const glm::dvec3 v = flow(p, bad);
            return std::isfinite(v.x) && std::isfinite(v.y) ? v : glm::dvec3(0.0);
        });
        const auto expected = licVolumeReference(*zeroed, *noise, params, zeroed->dimensions);
        EXPECT_EQ(lic->bytes, expected->bytes) << "bad value " << bad;
        EXPECT_EQ(lic->value(5, 4, 1, 0), 0.0);  // empty where the vector is bad
        EXPECT_EQ(lic->value(5, 4, 1, 1), 0.0);
    }
}

TEST(LicReference, HugeAndTinyMagnitudesGiveTheSameStreaks) {
    const auto flow = [](glm::dvec3 p) { return glm::dvec3(-(p.y - 8), p.x - 8, 0.5) / 12.0; };
    const auto noise = noiseVolume({17, 17, 4});
    LicParameters params;
    params.steps = 10;
    const auto base = makeVectorVolume({17, 17, 4}, flow);
    const auto reference = licVolumeReference(*base, *noise, params, base->dimensions);
    // 2e38: every component fits a float but |v|^2 would overflow one (FLT_MAX is 3.4e38).
    for (double scale : {1e-30, 1e30, 2e38}) {
        const auto vectors =
            makeVectorVolume({17, 17, 4}, [&](glm::dvec3 p) { return flow(p) * scale; });
        ASSERT_EQ(vectors->nonFiniteCount, 0u);
        const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
        expectAllFinite(*lic);
        for (int z = 0; z < 4; ++z) {
            for (int y = 0; y < 17; ++y) {
                for (int x = 0; x < 17; ++x) {
                    // Normalised directions are scale invariant up to the float rounding of the
                    // scaled input (relative 6e-8 per component).
                    ASSERT_NEAR(lic->value(x, y, z, 0), reference->value(x, y, z, 0), 1e-5)
                        << "scale " << scale << " at " << x << " " << y << " " << z;
                    const double speed = reference->value(x, y, z, 1) * scale;
                    ASSERT_NEAR(lic->value(x, y, z, 1), speed, 1e-6 * speed + 1e-300);
                }
            }
        }
    }
}

TEST(LicReference, SlowRegionsAreEmptyAndStopTheTraces) {
    // Uniform flow along x whose speed ramps with x: below minSpeed 3 for x < 3.
    const auto vectors =
        makeVectorVolume({10, 3, 3}, [](glm::dvec3 p) { return glm::dvec3(p.x, 0, 0); });
    const auto noise = noiseVolume({10, 3, 3});
    LicParameters params;
    params.stepLength = 1.0;
    params.steps = 4;
    params.minSpeed = 3.0;
    const auto lic = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    for (int x = 0; x <= 3; ++x)
        EXPECT_EQ(lic->value(x, 1, 1, 0), 0.0) << x;   // at or below
    EXPECT_FLOAT_EQ(floatAt(*lic, 2, 1, 1, 1), 2.0f);  // the speed is still there
    // From x = 5 backward: 4, then the stage at 3 stalls: samples 4..9 (forward to the border).
    double sum = 0;
    for (int x = 4; x <= 9; ++x)
        sum += noise->value(x, 1, 1);
    EXPECT_NEAR(lic->value(5, 1, 1, 0), sum / 6, 1e-6);
}

TEST(LicReference, AnisotropicSpacingFollowsTheWorldFlow) {
    // Rotation in world coordinates on a grid with spacing (2, 1, 1): a streamline is a world
    // circle, an ellipse in index space. Integrating index positions with world vectors would
    // leave the circle by several voxels.
    const glm::dvec3 spacing(2.0, 1.0, 1.0);
    const auto vectors = makeVectorVolume(
        {17, 33, 3},
        [&](glm::dvec3 p) {
            const glm::dvec3 world = p * spacing;
            return glm::dvec3(-(world.y - 16), world.x - 16, 0);
        },
        spacing);
    const VectorField field(*vectors);
    LicParameters params;
    params.stepLength = 0.25;
    params.steps = 100;
    const LicTrace trace = licTrace(field, params, {12, 16, 1}, 1);  // world (24, 16): r = 8
    ASSERT_EQ(trace.points.size(), 100u);
    for (const glm::dvec3& p : trace.points) {
        const glm::dvec3 world = field.indexToWorld(p);
        EXPECT_NEAR(glm::length(glm::dvec2(world) - glm::dvec2(16, 16)), 8.0, 1e-5);
    }
}

TEST(LicReference, BadInputsNameTheFieldAndTheComponents) {
    const auto scalar = makeScalarVolume({4, 4, 4}, [](glm::dvec3) { return 1.0; });
    try {
        const VectorField field(*scalar, "LicVolume");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "LicVolume: vectors 'test' has 1 components, expected 3");
    }
    const auto vectors = makeVectorVolume({4, 4, 4}, [](glm::dvec3) { return glm::dvec3(1.0); });
    try {
        const LicNoiseField noise(*vectors, "LicVolume");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "LicVolume: noise 'test' has 3 components, expected 1");
    }
}

}  // namespace
}  // namespace strata
