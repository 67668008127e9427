// Noise generators: the random generator against its published reference outputs, the Halton
// points against hand-computed radical inverses, white noise reproducibility and statistics,
// Halton splats and the Gaussian blur against closed forms.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include "algorithm/noise.h"
#include "flow_test_support.h"
#include "processors/flow/noise_volume.h"

namespace strata {
namespace {

TEST(SplitMix64, MatchesTheReferenceImplementation) {
    // Outputs of Vigna's splitmix64.c started at state 0 (also quoted by Java's SplittableRandom
    // test vectors).
    SplitMix64 rng(0);
    EXPECT_EQ(rng.next(), 0xE220A8397B1DCDAFull);
    EXPECT_EQ(rng.next(), 0x6E789E6AA1B965F4ull);
    EXPECT_EQ(rng.next(), 0x06C45D188009454Full);
    EXPECT_EQ(SplitMix64::counterBased(0, 2), 0x06C45D188009454Full);
}

TEST(SplitMix64, BelowStaysInRangeAndHitsEveryValue) {
    SplitMix64 rng(7);
    std::vector<int> hits(5, 0);
    for (int i = 0; i < 5000; ++i) {
        const auto v = rng.below(5);
        ASSERT_LT(v, 5u);
        ++hits[v];
    }
    // Each bin expects 1000; 5 sigma of a binomial(5000, 0.2) is about 140.
    for (int h : hits)
        EXPECT_NEAR(h, 1000, 140);
}

TEST(Halton, FirstPointsInBases235) {
    // Radical inverses by hand: 1 = 1_b -> 1/b; 2 = 10_2 -> 1/4, 2_3 -> 2/3, 2_5 -> 2/5;
    // 3 = 11_2 -> 3/4, 10_3 -> 1/9, 3_5 -> 3/5; 4 = 100_2 -> 1/8, 11_3 -> 4/9, 4_5 -> 4/5;
    // 5 = 101_2 -> 5/8, 12_3 -> 7/9, 10_5 -> 1/25.
    const glm::dvec3 expected[] = {{1.0 / 2, 1.0 / 3, 1.0 / 5},
                                   {1.0 / 4, 2.0 / 3, 2.0 / 5},
                                   {3.0 / 4, 1.0 / 9, 3.0 / 5},
                                   {1.0 / 8, 4.0 / 9, 4.0 / 5},
                                   {5.0 / 8, 7.0 / 9, 1.0 / 25}};
    for (int i = 0; i < 5; ++i) {
        const glm::dvec3 p = halton235(static_cast<std::uint64_t>(i + 1));
        for (int c = 0; c < 3; ++c) {
            // The implementation divides one exact integer by b^k: correctly rounded, so equal
            // to the quotient written here.
            EXPECT_EQ(p[c], expected[i][c]) << "point " << i + 1 << " component " << c;
        }
    }
    EXPECT_EQ(halton235(0), glm::dvec3(0.0));
    // Base 2 point 6 = 110_2 -> 0.011_2 = 3/8; base 3 point 9 = 100_3 -> 1/27.
    EXPECT_EQ(radicalInverse(6, 2), 3.0 / 8);
    EXPECT_EQ(radicalInverse(9, 3), 1.0 / 27);
}

TEST(WhiteNoise, ReproduciblePerSeedAndExactlyTheGeneratorsBits) {
    const NoiseGrid a = whiteNoise({8, 7, 6}, 1);
    const NoiseGrid b = whiteNoise({8, 7, 6}, 1);
    const NoiseGrid c = whiteNoise({8, 7, 6}, 2);
    EXPECT_EQ(a.values, b.values);
    EXPECT_NE(a.values, c.values);
    // Voxel i holds the top 24 bits of output i of SplitMix64(seed): 0x910a2d.. / 2^24 for
    // seed 1, voxel 0.
    EXPECT_EQ(a.values[0], static_cast<float>(0x910A2D) / 16777216.0f);
    EXPECT_EQ(a.values[1], static_cast<float>(0xBEEB8D) / 16777216.0f);
    EXPECT_EQ(a.values[2], static_cast<float>(0xF893A2) / 16777216.0f);
}

TEST(WhiteNoise, UniformAndUncorrelated) {
    const glm::ivec3 dims(32, 32, 32);
    const NoiseGrid g = whiteNoise(dims, 12345);
    const double n = static_cast<double>(g.values.size());
    double sum = 0, sumSquares = 0, neighbour = 0;
    for (std::size_t i = 0; i < g.values.size(); ++i) {
        ASSERT_GE(g.values[i], 0.0f);
        ASSERT_LT(g.values[i], 1.0f);
        sum += g.values[i];
        sumSquares += double(g.values[i]) * g.values[i];
        if (i + 1 < g.values.size())
            neighbour += (g.values[i] - 0.5) * (g.values[i + 1] - 0.5);
    }
    const double mean = sum / n, variance = sumSquares / n - mean * mean;
    // Uniform [0, 1): mean 1/2 with standard error sqrt(1/12 / n) = 0.0016 here; variance 1/12;
    // lag-1 covariance 0 with standard error 1/12 / sqrt(n) = 0.00046. Bounds are 5 sigma.
    EXPECT_NEAR(mean, 0.5, 0.008);
    EXPECT_NEAR(variance, 1.0 / 12.0, 0.003);
    EXPECT_NEAR(neighbour / n, 0.0, 0.0023);
}

TEST(HaltonNoise, BlobsSitOnTheHaltonPoints) {
    const glm::ivec3 dims(33, 33, 33);
    // Radius 1.5 and 3 points: the points (1/2, 1/3, 1/5) * 32 etc. are far apart.
    const NoiseGrid g = haltonNoise(dims, 3, 1.5, 0);
    double maxValue = 0;
    for (float v : g.values) {
        ASSERT_GE(v, 0.0f);
        ASSERT_LE(v, 1.0f);
        maxValue = std::max(maxValue, double(v));
    }
    // Point 1 lands on voxel (16, 32/3, 6.4); the nearest voxel (16, 11, 6) is at distance
    // d^2 = (1/3)^2 + 0.4^2, so the profile (1 - d^2/r^2)^2 gives its value exactly.
    const double d2 = (11 - 32.0 / 3) * (11 - 32.0 / 3) + (6 - 6.4) * (6 - 6.4);
    const double expected = (1 - d2 / 2.25) * (1 - d2 / 2.25);
    EXPECT_NEAR(g.values[g.index(16, 11, 6)], expected, 1e-6);
    // Far from all three points the noise is zero.
    EXPECT_EQ(g.values[g.index(0, 0, 32)], 0.0f);
    // The blob is compact: nothing at distance >= r from every point. Count non-zero voxels:
    // a ball of radius 1.5 holds at most 4/3 pi 1.5^3 + surface terms < 33 lattice points.
    const auto nonZero =
        std::count_if(g.values.begin(), g.values.end(), [](float v) { return v > 0; });
    EXPECT_GT(nonZero, 3);
    EXPECT_LE(nonZero, 3 * 33);
}

TEST(HaltonNoise, SeedShiftsAllPointsAndIsReproducible) {
    const glm::ivec3 dims(16, 16, 16);
    EXPECT_EQ(haltonNoise(dims, 50, 1.5, 3).values, haltonNoise(dims, 50, 1.5, 3).values);
    EXPECT_NE(haltonNoise(dims, 50, 1.5, 3).values, haltonNoise(dims, 50, 1.5, 4).values);
}

TEST(GaussianBlur, ConstantStaysConstantAndImpulseBecomesGaussian) {
    NoiseGrid constant;
    constant.dimensions = {9, 10, 11};
    constant.values.assign(990, 0.375f);
    gaussianBlur(constant, 1.3);
    for (float v : constant.values)
        ASSERT_EQ(v, 0.375f);

    NoiseGrid impulse;
    impulse.dimensions = {21, 21, 21};
    impulse.values.assign(21 * 21 * 21, 0.0f);
    impulse.values[impulse.index(10, 10, 10)] = 1.0f;
    const double sigma = 1.5;
    gaussianBlur(impulse, sigma);
    // Separable kernel: value = g(dx) g(dy) g(dz) with the discrete normalised 1D kernel.
    const int radius = static_cast<int>(std::ceil(3 * sigma));
    double norm = 0;
    for (int i = -radius; i <= radius; ++i)
        norm += std::exp(-0.5 * i * i / (sigma * sigma));
    const auto g = [&](int d) {
        return std::abs(d) > radius ? 0.0 : std::exp(-0.5 * d * d / (sigma * sigma)) / norm;
    };
    double total = 0;
    for (int z = 0; z < 21; ++z) {
        for (int y = 0; y < 21; ++y) {
            for (int x = 0; x < 21; ++x) {
                const double expected = g(x - 10) * g(y - 10) * g(z - 10);
                // float storage after each of the three passes: relative 1e-6.
                ASSERT_NEAR(impulse.values[impulse.index(x, y, z)], expected,
                            1e-6 * g(0) * g(0) * g(0))
                    << x << " " << y << " " << z;
                total += impulse.values[impulse.index(x, y, z)];
            }
        }
    }
    EXPECT_NEAR(total, 1.0, 1e-5);
}

// The processor: the generators' values in a float32 volume whose corner samples span the box.
TEST(NoiseVolumeProcessor, OutputsTheGeneratorsValuesOverTheBox) {
    Network network;
    auto& noise = network.emplace<NoiseVolume>("noise");
    auto& capture = network.emplace<test::Capture<Volume>>("capture");
    network.connect("noise.volume", "capture.input");
    noise.property("type")->setJson("white", "t");
    noise.property("units")->setJson("voxels", "t");
    noise.property("dimensions")->setJson(Json::array({5, 4, 1}), "t");
    noise.property("seed")->setJson(9, "t");
    noise.property("origin")->setJson(Json::array({1, 2, 3}), "t");
    noise.property("size")->setJson(Json::array({2, 3, 4}), "t");
    network.compile().run();
    const Volume& v = *capture.data;
    v.validate("test");
    EXPECT_EQ(v.components, 1);
    EXPECT_EQ(v.format, VoxelFormat::Float32);
    EXPECT_EQ(v.origin, glm::dvec3(1, 2, 3));
    // size / (dimensions - 1); an axis of one sample gets the whole size.
    EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1.0, 4.0));
    EXPECT_EQ(v.worldBounds().max, glm::dvec3(3, 5, 3));
    const NoiseGrid expected = whiteNoise({5, 4, 1}, 9);
    for (int y = 0; y < 4; ++y) {
        for (int x = 0; x < 5; ++x)
            EXPECT_EQ(float(v.value(x, y, 0)), expected.values[expected.index(x, y, 0)]);
    }

    noise.property("type")->setJson("halton", "t");
    noise.property("dimensions")->setJson(Json::array({16, 16, 16}), "t");
    noise.property("points")->setJson(40, "t");
    noise.property("splatRadius")->setJson(2.0, "t");
    noise.property("blur")->setJson(0.8, "t");
    network.compile().run();
    NoiseGrid halton = haltonNoise({16, 16, 16}, 40, 2.0, 9);
    gaussianBlur(halton, 0.8);
    std::vector<float> values(capture.data->voxelCount());
    std::memcpy(values.data(), capture.data->bytes.data(), capture.data->bytes.size());
    EXPECT_EQ(values, halton.values);
    EXPECT_GT(capture.data->valueRange.y, 0.0);
    EXPECT_LE(capture.data->valueRange.y, 1.0);
}

// World units over an anisotropic box (the carotid's 75 x 48 x 44): cubic voxels, and halton
// blobs that are round in the world: every voxel holds the closed-form profile of its world
// distance from the blob's centre.
TEST(NoiseVolumeProcessor, WorldFeatureSizeGivesRoundFeaturesOnAnAnisotropicBox) {
    Network network;
    auto& box = network.emplace<test::VolumeInput>("box");
    auto& noise = network.emplace<NoiseVolume>("noise");
    auto& capture = network.emplace<test::Capture<Volume>>("capture");
    network.connect("box.volume", "noise.box");
    network.connect("noise.volume", "capture.input");
    // A flow grid of 76 x 25 x 45 with spacing (1, 2, 1) at (100, 80, 1): box 75 x 48 x 44.
    box.set(test::makeVectorVolume(
        {76, 25, 45}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); }, glm::dvec3(1, 2, 1),
        glm::dvec3(100, 80, 1)));
    noise.property("featureSize")->setJson(3.0, "t");  // blob diameter 3, 1.5 voxels per radius
    noise.property("coverage")->setJson(0.0001, "t");  // 75 x 48 x 44 x 1e-4 / (pi 27 / 6): 1
    noise.property("seed")->setJson(0, "t");           // the first Halton point, unshifted
    network.compile().run();
    const Volume& v = *capture.data;
    EXPECT_EQ(noise.statistics()["points"], 1);
    // round(extent / 1) + 1 voxels of 1 (3 / (2 x 1.5)) per axis.
    EXPECT_EQ(v.dimensions, glm::ivec3(76, 49, 45));
    EXPECT_EQ(v.spacing, glm::dvec3(1.0));
    EXPECT_EQ(v.origin, glm::dvec3(100, 80, 1));
    EXPECT_EQ(v.worldBounds().max, glm::dvec3(175, 128, 45));
    const glm::dvec3 centre = v.origin + halton235(1) * glm::dvec3(75, 48, 44);
    for (int z = 0; z < v.dimensions.z; ++z) {
        for (int y = 0; y < v.dimensions.y; ++y) {
            for (int x = 0; x < v.dimensions.x; ++x) {
                const glm::dvec3 world = v.origin + glm::dvec3(x, y, z) * v.spacing;
                const double q = std::pow(glm::length(world - centre) / 1.5, 2);
                const double expected = q < 1 ? (1 - q) * (1 - q) : 0.0;
                ASSERT_NEAR(v.value(x, y, z), expected, 1e-6) << x << " " << y << " " << z;
            }
        }
    }

    // A box whose extents are not whole voxels: spacing within half a voxel over the extent
    // per axis (here 1.3 %), blobs still round (radii per axis from the actual spacing).
    box.set(test::makeVectorVolume(
        {20, 12, 9}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); }, glm::dvec3(1.9, 1.3, 0.7)));
    noise.property("featureSize")->setJson(2.0, "t");  // voxels of 2 / 3
    network.compile().run();
    const Volume& w = *capture.data;
    const glm::dvec3 extent(19 * 1.9, 11 * 1.3, 8 * 0.7);
    for (int a = 0; a < 3; ++a) {
        EXPECT_EQ(w.dimensions[a], std::lround(extent[a] * 1.5) + 1) << a;
        EXPECT_NEAR(w.spacing[a], 2.0 / 3.0, 0.5 * (2.0 / 3.0) * (2.0 / 3.0) / extent[a]) << a;
    }
    const glm::dvec3 c = halton235(1) * extent;
    for (int z = 0; z < w.dimensions.z; ++z) {
        for (int y = 0; y < w.dimensions.y; ++y) {
            for (int x = 0; x < w.dimensions.x; ++x) {
                const double q =
                    std::pow(glm::length(glm::dvec3(x, y, z) * w.spacing - c) / 1.0, 2);
                ASSERT_NEAR(w.value(x, y, z), q < 1 ? (1 - q) * (1 - q) : 0.0, 1e-6);
            }
        }
    }
}

// The same world feature size over boxes of other sizes: the same voxel size, and the number of
// points grows with the box volume (coverage).
TEST(NoiseVolumeProcessor, WorldUnitsDoNotDependOnTheBoxSize) {
    Network network;
    auto& box = network.emplace<test::VolumeInput>("box");
    auto& noise = network.emplace<NoiseVolume>("noise");
    auto& capture = network.emplace<test::Capture<Volume>>("capture");
    network.connect("box.volume", "noise.box");
    network.connect("noise.volume", "capture.input");
    noise.property("featureSize")->setJson(1.5, "t");
    noise.property("coverage")->setJson(0.1, "t");
    const auto flowOf = [](glm::ivec3 dims, double spacing) {
        return test::makeVectorVolume(
            dims, [](glm::dvec3) { return glm::dvec3(1, 0, 0); }, glm::dvec3(spacing));
    };
    box.set(flowOf({31, 21, 11}, 1.0));
    network.compile().run();
    const glm::dvec3 small = capture.data->spacing;
    const int smallPoints = noise.statistics()["points"];
    box.set(flowOf({31, 21, 11}, 2.0));  // twice the box on every axis, same voxel count
    network.compile().run();
    EXPECT_EQ(capture.data->spacing, small);
    EXPECT_EQ(capture.data->dimensions, glm::ivec3(121, 81, 41));
    const int largePoints = noise.statistics()["points"];
    // 30 x 20 x 10 x 0.1 / (pi 1.5^3 / 6) = 339.5 -> 340; eight times the volume: 2716.
    EXPECT_EQ(smallPoints, 340);
    EXPECT_EQ(largePoints, 2716);
}

TEST(NoiseVolumeProcessor, UnitsRefuseTheOtherSystemsPropertiesAndOldFilesLoadAsVoxels) {
    Network network;
    auto& noise = network.emplace<NoiseVolume>("noise");
    network.emplace<test::Capture<Volume>>("capture");
    network.connect("noise.volume", "capture.input");
    const auto message = [&] {
        try {
            network.compile().run();
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    noise.property("dimensions")->setJson(Json::array({16, 16, 16}), "t");
    EXPECT_EQ(message(),
              "processor 'noise' (NoiseVolume) failed: NoiseVolume: dimensions [16, 16, 16] apply "
              "to units 'voxels'; with units 'world' set featureSize and coverage (data units)");
    noise.property("units")->setJson("voxels", "t");
    noise.property("featureSize")->setJson(0.1, "t");
    EXPECT_EQ(message(),
              "processor 'noise' (NoiseVolume) failed: NoiseVolume: featureSize 0.1 apply to "
              "units 'world'; with units 'voxels' set dimensions and points");
    noise.property("units")->setJson("world", "t");
    noise.property("dimensions")->resetToDefault();
    noise.property("featureSize")->setJson(0.001, "t");
    EXPECT_EQ(message(),
              "processor 'noise' (NoiseVolume) failed: NoiseVolume: featureSize 0.001 over the box "
              "1 x 1 x 1 needs more than 512 voxels on an axis; use a featureSize of at least "
              "0.005870841487279843");

    // A saved entry that sets the grid in voxels and says nothing about units is from before
    // units existed; one that says nothing at all gets today's defaults.
    NoiseVolume old("old");
    old.loaded(Json{{"dimensions", {128, 128, 128}}, {"points", 8000}});
    EXPECT_EQ(old.property("units")->toJson(), "voxels");
    NoiseVolume fresh("fresh");
    fresh.loaded(Json::object());
    EXPECT_EQ(fresh.property("units")->toJson(), "world");
}

}  // namespace
}  // namespace strata
