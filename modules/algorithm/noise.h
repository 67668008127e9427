#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

// Noise for 3D LIC and random seeding. Everything here is bit-reproducible across compilers and
// standard libraries: no std::uniform_*_distribution (whose output the standard leaves to the
// implementation), only integer hashing and exact conversions.

namespace strata {

// SplitMix64 (Steele, Lea and Flood 2014; Vigna's reference splitmix64.c): output i of the
// generator started at `state` is mix(state + (i + 1) * 0x9E3779B97F4A7C15), so the i-th value
// can also be computed directly (counterBased), which is how white noise fills voxels.
class SplitMix64 {
public:
    explicit SplitMix64(std::uint64_t state) : state_(state) {}

    std::uint64_t next() { return mix(state_ += kGamma); }
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
    // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift; bias below 2^-32 for n < 2^32).
    std::uint64_t below(std::uint64_t n);

    static constexpr std::uint64_t kGamma = 0x9E3779B97F4A7C15ull;
    static std::uint64_t mix(std::uint64_t z);
    // Output `index` (0-based) of SplitMix64(state), without stepping through the others.
    static std::uint64_t counterBased(std::uint64_t state, std::uint64_t index) {
        return mix(state + (index + 1) * kGamma);
    }

private:
    std::uint64_t state_;
};

// The radical inverse of `index` in `base` (Halton's van der Corput sequence): the digits of
// index in base b mirrored behind the radix point. index 1, 2, 3 in base 2: 1/2, 1/4, 3/4.
double radicalInverse(std::uint64_t index, unsigned base);
// Point `index` of the 3D Halton sequence in bases 2, 3 and 5. Index 0 is the origin, so
// sequences start at 1.
glm::dvec3 halton235(std::uint64_t index);

// A scalar grid in memory (x fastest), the noise generators' output.
struct NoiseGrid {
    glm::ivec3 dimensions{0};
    std::vector<float> values;

    std::size_t index(int x, int y, int z) const {
        return (static_cast<std::size_t>(z) * dimensions.y + y) * dimensions.x + x;
    }
};

// Uniform white noise in [0, 1): voxel i holds the top 24 bits of SplitMix64 output i for
// `seed`, so every float is exactly k / 2^24 and the volume depends on the seed only.
NoiseGrid whiteNoise(glm::ivec3 dimensions, std::uint64_t seed);

// Sparse noise (the paper's Fig. 5b): `pointCount` points of the Halton sequence (bases 2, 3, 5,
// indices 1..pointCount) in the unit cube, shifted modulo 1 by a random offset drawn from `seed`
// (a Cranley-Patterson rotation: the points stay equally well spread; seed 0 is no shift).
// Each point is a soft blob of radius `splatRadius` voxels with the compact profile
// (1 - (d / r)^2)^2; overlapping blobs take the maximum, so values stay in [0, 1].
// The unit cube maps onto the grid corners: point p lands at voxel coordinates p * (dims - 1).
NoiseGrid haltonNoise(glm::ivec3 dimensions, int pointCount, double splatRadius,
                      std::uint64_t seed);
// The same with a radius per axis (voxels): an ellipsoid in voxels, so that blobs are round in
// the world on a grid whose spacing differs per axis (NoiseVolume's world units). The profile
// is (1 - q)^2 with q = sum over axes of (d_a / r_a)^2.
NoiseGrid haltonNoise(glm::ivec3 dimensions, int pointCount, glm::dvec3 splatRadius,
                      std::uint64_t seed);

// Separable Gaussian blur with standard deviation `sigma` voxels (kernel radius ceil(3 sigma),
// weights normalised to sum 1, clamp-to-edge at the borders so a constant stays constant).
// sigma 0 leaves the grid unchanged.
void gaussianBlur(NoiseGrid& grid, double sigma);

}  // namespace strata
