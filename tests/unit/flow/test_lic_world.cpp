// The LIC reference (modules/algorithm/lic.h) in world units and with contrast normalisation:
// streaks along a solid-body rotation get longer with the kernel and not wider, the same world
// parameters give the same LIC on grids of other resolutions and spacings, and the contrast
// step gives the stated standard deviation whatever the kernel length.

#include <gtest/gtest.h>

#include <climits>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "flow_test_support.h"

namespace strata {
namespace {

using test::makeScalarVolume;
using test::makeVectorVolume;

std::shared_ptr<Volume> whiteNoiseVolume(glm::ivec3 dims, std::uint64_t seed = 3) {
    const NoiseGrid g = whiteNoise(dims, seed);
    return makeScalarVolume(
        dims, [&](glm::dvec3 p) { return g.values[g.index(int(p.x), int(p.y), int(p.z))]; });
}

TEST(LicWorld, StepsForALength) {
    EXPECT_EQ(licStepsFor(10.0, 0.5), 20);
    EXPECT_EQ(licStepsFor(10.0, 0.3), 34);  // steps of 0.294: never longer than asked
    EXPECT_EQ(licStepsFor(0.1, 0.5), 1);
    EXPECT_EQ(licStepsFor(0.0, 0.5), 0);
    EXPECT_EQ(licStepsFor(0.3 * 3, 0.3), 3);  // 0.9 / 0.3 = 3.0000000000000004
    EXPECT_EQ(licStepsFor(1e30, 1e-9), INT_MAX);
}

// Lag (in the samples' spacing units) at which the autocorrelation of the sequences first
// falls to 0.5, linearly interpolated between lags; the mean and variance are over all samples.
double correlationLength(const std::vector<std::vector<double>>& sequences, bool periodic,
                         double spacing) {
    double sum = 0, squares = 0;
    std::size_t n = 0;
    for (const auto& s : sequences) {
        for (double v : s) {
            sum += v;
            ++n;
        }
    }
    const double mean = sum / n;
    for (const auto& s : sequences) {
        for (double v : s)
            squares += (v - mean) * (v - mean);
    }
    const double variance = squares / n;
    double previous = 1.0;
    for (int lag = 1; lag < 200; ++lag) {
        double products = 0;
        std::size_t pairs = 0;
        for (const auto& s : sequences) {
            const int size = static_cast<int>(s.size());
            for (int i = 0; i < size; ++i) {
                const int j = i + lag;
                if (j >= size && !periodic)
                    break;
                products += (s[i] - mean) * (s[j % size] - mean);
                ++pairs;
            }
        }
        const double rho = products / pairs / variance;
        if (rho <= 0.5)
            return spacing * (lag - 1 + (previous - 0.5) / (previous - rho));
        previous = rho;
    }
    return INFINITY;
}

// Solid-body rotation about the z axis through (32, 32) on 65 x 65 x 3 voxels of spacing 1:
// streamlines are exact circles and trilinear interpolation is exact. White noise with one
// noise voxel per world unit. The LIC is sampled on circles (the flow direction) and on radial
// lines (across it), both every 0.25 world units, for radii 10 to 26.
TEST(LicWorld, StreaksGrowWithTheKernelAlongTheFlowAndNotAcrossIt) {
    const auto vectors = makeVectorVolume(
        {65, 65, 3}, [](glm::dvec3 p) { return glm::dvec3(-(p.y - 32), p.x - 32, 0); });
    const auto noise = whiteNoiseVolume({65, 65, 3}, 17);
    const VectorField field(*vectors);
    const LicNoiseField noiseField(*noise);
    const double delta = 0.25;
    std::vector<double> along, across;
    for (double length : {2.0, 4.0, 8.0}) {
        LicParameters params;
        params.metric = LicMetric::World;
        params.kernel = LicKernel::Box;
        params.steps = licStepsFor(length, 0.25);
        params.stepLength = length / params.steps;
        const auto at = [&](double r, double angle) {
            return licAt(field, noiseField, params,
                         {32 + r * std::cos(angle), 32 + r * std::sin(angle), 1})
                .intensity;
        };
        std::vector<std::vector<double>> circles, radials;
        for (double r = 10; r <= 26; r += 1.0) {
            const int count = static_cast<int>(std::lround(2 * std::numbers::pi * r / delta));
            std::vector<double> circle;
            for (int k = 0; k < count; ++k)
                circle.push_back(at(r, 2 * std::numbers::pi * k / count));
            circles.push_back(std::move(circle));
        }
        for (int k = 0; k < 96; ++k) {
            std::vector<double> radial;
            for (double r = 10; r <= 26; r += delta)
                radial.push_back(at(r, 2 * std::numbers::pi * k / 96));
            radials.push_back(std::move(radial));
        }
        along.push_back(correlationLength(circles, true, delta));
        across.push_back(correlationLength(radials, false, delta));
        std::printf("length %.0f each way: correlation length along %.3f, across %.3f\n", length,
                    along.back(), across.back());
    }
    // A box kernel of total length 2L over uncorrelated samples has a triangular
    // autocorrelation that halves at a lag of L; the noise's own correlation (trilinear white
    // noise: halved at about 0.6 voxel) widens it a little. Across the flow the streaks are as
    // wide as the noise's features, whatever the kernel. Measured: along 2.36, 4.46, 8.40;
    // across 0.70, 0.70, 0.74.
    for (int i = 0; i < 3; ++i) {
        const double length = 2.0 * (1 << i);
        EXPECT_GT(along[i], 0.85 * length) << i;
        EXPECT_LT(along[i], 1.25 * length) << i;
        EXPECT_LT(across[i], 1.0) << i;
        EXPECT_GT(along[i], 2.0 * across[i]) << i;
    }
    EXPECT_GT(along[1] / along[0], 1.6);
    EXPECT_GT(along[2] / along[1], 1.6);
    EXPECT_LT(std::abs(across[2] / across[0] - 1), 0.15);
}

// The field of a solid-body rotation about the z axis through world (16, 16), on a grid over
// the world box [0, 32]^2 x [0, 4] with the given number of voxels per axis.
std::shared_ptr<Volume> rotationOver(glm::ivec3 dims) {
    const glm::dvec3 spacing = glm::dvec3(32, 32, 4) / glm::dvec3(dims - 1);
    return makeVectorVolume(
        dims,
        [&](glm::dvec3 p) {
            const glm::dvec3 world = p * spacing;
            return glm::dvec3(-(world.y - 16), world.x - 16, 0);
        },
        spacing);
}

// The same world box and field on three grids: spacing 1 (33 x 33 x 5), 0.5 (65 x 65 x 9) and
// the anisotropic (0.5, 1, 2) (65 x 33 x 3). The field is linear, so every grid represents it
// exactly, and with world units the streamlines are the same world curves sampled at the same
// world arc lengths: the LIC at a shared world point differs by rounding only.
TEST(LicWorld, WorldUnitsGiveTheSameLicOnGridsOfOtherResolutions) {
    const auto coarse = rotationOver({33, 33, 5});
    const auto fine = rotationOver({65, 65, 9});
    const auto anisotropic = rotationOver({65, 33, 3});
    // The noise is sampled in the normalised box, the same for all three.
    const auto noise = whiteNoiseVolume({33, 33, 9}, 5);
    LicParameters params;
    params.metric = LicMetric::World;
    params.kernel = LicKernel::Hann;
    params.steps = licStepsFor(6.0, 0.5);
    params.stepLength = 6.0 / params.steps;
    const auto a = licVolumeReference(*coarse, *noise, params, coarse->dimensions);
    const auto b = licVolumeReference(*fine, *noise, params, fine->dimensions);
    const auto c = licVolumeReference(*anisotropic, *noise, params, anisotropic->dimensions);
    double fineDifference = 0, anisotropicDifference = 0, spread = 0;
    for (int z = 0; z < 5; z += 2) {
        for (int y = 0; y < 33; ++y) {
            for (int x = 0; x < 33; ++x) {
                const double v = a->value(x, y, z, 0);
                fineDifference =
                    std::max(fineDifference, std::abs(b->value(2 * x, 2 * y, 2 * z, 0) - v));
                anisotropicDifference =
                    std::max(anisotropicDifference, std::abs(c->value(2 * x, y, z / 2, 0) - v));
                spread = std::max(spread, std::abs(v - 0.5));
            }
        }
    }
    std::printf("largest difference: fine grid %.3g, anisotropic grid %.3g\n", fineDifference,
                anisotropicDifference);
    // Float output (2^-24 relative) plus double rounding of the positions: 1e-6 is far below
    // one noise sample's share of a streak (about 1e-2) and far above float rounding. (Measured
    // 0 for both: the spacings are powers of two, so the positions scale exactly.)
    EXPECT_LT(fineDifference, 1e-6);
    EXPECT_LT(anisotropicDifference, 1e-6);
    EXPECT_GT(spread, 0.05);  // the LIC is not flat, so agreeing means something

    // The same numbers in vector voxels are other world lengths on the other grids: the
    // comparison fails by far, which is what world units are for.
    LicParameters voxels = params;
    voxels.metric = LicMetric::Index;
    const auto av = licVolumeReference(*coarse, *noise, voxels, coarse->dimensions);
    const auto bv = licVolumeReference(*fine, *noise, voxels, fine->dimensions);
    double voxelDifference = 0;
    for (int y = 0; y < 33; ++y) {
        for (int x = 0; x < 33; ++x) {
            voxelDifference = std::max(
                voxelDifference, std::abs(bv->value(2 * x, 2 * y, 2, 0) - av->value(x, y, 1, 0)));
        }
    }
    EXPECT_GT(voxelDifference, 0.05);
}

// Non-empty intensities of a LIC volume and their mean and standard deviation.
struct Moments {
    double mean = 0, deviation = 0;
    std::size_t count = 0;
};

Moments moments(const Volume& lic) {
    Moments m;
    double sum = 0, squares = 0;
    for (int z = 0; z < lic.dimensions.z; ++z) {
        for (int y = 0; y < lic.dimensions.y; ++y) {
            for (int x = 0; x < lic.dimensions.x; ++x) {
                if (lic.value(x, y, z, 1) > 0) {  // speed: the rotation is still only on its axis
                    sum += lic.value(x, y, z, 0);
                    ++m.count;
                }
            }
        }
    }
    m.mean = sum / m.count;
    for (int z = 0; z < lic.dimensions.z; ++z) {
        for (int y = 0; y < lic.dimensions.y; ++y) {
            for (int x = 0; x < lic.dimensions.x; ++x) {
                if (lic.value(x, y, z, 1) > 0)
                    squares += std::pow(lic.value(x, y, z, 0) - m.mean, 2);
            }
        }
    }
    m.deviation = std::sqrt(squares / m.count);
    return m;
}

// Without normalisation the streaks fade into grey as the kernel grows (the deviation of a mean
// of n independent samples is 1/sqrt(n) of theirs); with it the deviation is the one asked for.
TEST(LicContrast, NormalisedDeviationIsTheStatedOneForEveryKernelLength) {
    const auto vectors = rotationOver({33, 33, 5});
    const auto noise = whiteNoiseVolume({33, 33, 9}, 21);
    std::vector<double> raw;
    for (double length : {1.0, 4.0, 12.0}) {
        LicParameters params;
        params.metric = LicMetric::World;
        params.kernel = LicKernel::Hann;
        params.steps = licStepsFor(length, 0.5);
        params.stepLength = length / params.steps;
        const Moments plain =
            moments(*licVolumeReference(*vectors, *noise, params, vectors->dimensions));
        raw.push_back(plain.deviation);
        for (double deviation : {0.05, 0.15}) {
            params.contrast = LicContrast::Normalize;
            params.contrastDeviation = deviation;
            const std::vector<LicRawVoxel> values =
                licRawReference(*vectors, *noise, params, vectors->dimensions);
            std::vector<float> out;
            const LicContrastStatistics stats =
                licApplyContrast(values, LicNoiseField(*noise).mean(), params, out);
            const Moments normalised =
                moments(*licVolumeReference(*vectors, *noise, params, vectors->dimensions));
            std::printf(
                "length %4.1f: plain deviation %.4f; normalised to %.2f: mean %.6f "
                "deviation %.6f, %zu of %zu clamped\n",
                length, plain.deviation, deviation, normalised.mean, normalised.deviation,
                stats.clamped, stats.voxels);
            EXPECT_EQ(stats.voxels, normalised.count);
            if (stats.clamped == 0) {
                // Exact up to the float output: 1e-6.
                EXPECT_NEAR(normalised.mean, 0.5, 1e-6);
                EXPECT_NEAR(normalised.deviation, deviation, 1e-6);
            } else {
                // Clamping the tails beyond 0.5 / deviation standard deviations pulls the
                // deviation in a little: within 2 % when under 1 % of the voxels clamp.
                EXPECT_LT(stats.clamped, stats.voxels / 100);
                EXPECT_NEAR(normalised.mean, 0.5, 0.01 * deviation);
                EXPECT_NEAR(normalised.deviation, deviation, 0.02 * deviation);
            }
        }
    }
    // Measured: 0.177, 0.104, 0.068 (the samples 0.5 apart are correlated over the noise's
    // voxel, so the fall is slower than 1/sqrt(n)); normalised: 0.050000 and 0.150000, none
    // clamped.
    EXPECT_LT(raw[1], 0.75 * raw[0]);
    EXPECT_LT(raw[2], 0.75 * raw[1]);
}

// Traces cut short (at the border of the domain here) average fewer samples, so their plain
// mean varies more: the beads at the walls. The gain sum(w) / sqrt(sum(w^2)) evens that out.
TEST(LicContrast, GainEvensOutTracesCutShortAtTheBorder) {
    const auto vectors =
        makeVectorVolume({40, 24, 24}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); });
    const auto noise = whiteNoiseVolume({40, 24, 24}, 8);
    LicParameters params;
    params.metric = LicMetric::World;
    params.steps = 16;
    params.stepLength = 0.5;
    const std::vector<LicRawVoxel> raw =
        licRawReference(*vectors, *noise, params, vectors->dimensions);
    const double noiseMean = LicNoiseField(*noise).mean();
    // Deviation of the plain mean and of (mean - noise mean) * gain over the plane x.
    const auto deviations = [&](int x) {
        double plain = 0, plainSquares = 0, scaled = 0, scaledSquares = 0;
        int n = 0;
        for (int z = 0; z < 24; ++z) {
            for (int y = 0; y < 24; ++y, ++n) {
                const LicRawVoxel& v = raw[(std::size_t(z) * 24 + y) * 40 + x];
                const double s = (v.intensity - noiseMean) * v.gain;
                plain += v.intensity;
                plainSquares += double(v.intensity) * v.intensity;
                scaled += s;
                scaledSquares += s * s;
            }
        }
        return std::pair{std::sqrt(plainSquares / n - std::pow(plain / n, 2)),
                         std::sqrt(scaledSquares / n - std::pow(scaled / n, 2))};
    };
    const auto [borderPlain, borderScaled] = deviations(0);  // the backward trace is empty
    const auto [middlePlain, middleScaled] = deviations(20);
    std::printf("plain deviation border %.4f middle %.4f; with gain border %.4f middle %.4f\n",
                borderPlain, middlePlain, borderScaled, middleScaled);
    // One trace of two: sqrt(2) more deviation for independent samples (measured 1.46); with
    // the gain within 10 % (measured 1.05).
    EXPECT_GT(borderPlain / middlePlain, 1.25);
    EXPECT_NEAR(borderScaled / middleScaled, 1.0, 0.1);
}

}  // namespace
}  // namespace strata
