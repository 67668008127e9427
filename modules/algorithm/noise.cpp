#include "noise.h"

#include <algorithm>
#include <cmath>

namespace strata {

std::uint64_t SplitMix64::mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

std::uint64_t SplitMix64::below(std::uint64_t n) {
    // The high 64 bits of a 64 x 64-bit product, from 32-bit halves (portable, no __int128).
    const std::uint64_t x = next();
    const std::uint64_t xLo = x & 0xFFFFFFFFull, xHi = x >> 32;
    const std::uint64_t nLo = n & 0xFFFFFFFFull, nHi = n >> 32;
    const std::uint64_t lolo = xLo * nLo, lohi = xLo * nHi, hilo = xHi * nLo, hihi = xHi * nHi;
    const std::uint64_t middle = (lolo >> 32) + (lohi & 0xFFFFFFFFull) + (hilo & 0xFFFFFFFFull);
    return hihi + (lohi >> 32) + (hilo >> 32) + (middle >> 32);
}

double radicalInverse(std::uint64_t index, unsigned base) {
    // Digits are accumulated as an integer numerator over base^k, then divided once: exact for
    // the first 2^53 / base^k points, where summing digit * base^-k term by term would round
    // at every step.
    std::uint64_t reversed = 0;
    double denominator = 1.0;
    while (index > 0) {
        reversed = reversed * base + index % base;
        denominator *= base;
        index /= base;
    }
    return static_cast<double>(reversed) / denominator;
}

glm::dvec3 halton235(std::uint64_t index) {
    return {radicalInverse(index, 2), radicalInverse(index, 3), radicalInverse(index, 5)};
}

NoiseGrid whiteNoise(glm::ivec3 dimensions, std::uint64_t seed) {
    NoiseGrid grid;
    grid.dimensions = dimensions;
    grid.values.resize(static_cast<std::size_t>(dimensions.x) * dimensions.y * dimensions.z);
    for (std::size_t i = 0; i < grid.values.size(); ++i) {
        grid.values[i] = static_cast<float>(SplitMix64::counterBased(seed, i) >> 40) * 0x1.0p-24f;
    }
    return grid;
}

NoiseGrid haltonNoise(glm::ivec3 dimensions, int pointCount, double splatRadius,
                      std::uint64_t seed) {
    return haltonNoise(dimensions, pointCount, glm::dvec3(splatRadius), seed);
}

NoiseGrid haltonNoise(glm::ivec3 dimensions, int pointCount, glm::dvec3 splatRadius,
                      std::uint64_t seed) {
    NoiseGrid grid;
    grid.dimensions = dimensions;
    grid.values.assign(static_cast<std::size_t>(dimensions.x) * dimensions.y * dimensions.z, 0.0f);
    glm::dvec3 shift(0.0);
    if (seed != 0) {
        SplitMix64 rng(seed);
        shift = {rng.uniform(), rng.uniform(), rng.uniform()};
    }
    const glm::dvec3 toVoxel = glm::dvec3(glm::max(dimensions - 1, glm::ivec3(0)));
    const glm::dvec3 r = splatRadius;
    for (int n = 1; n <= pointCount; ++n) {
        const glm::dvec3 p = glm::fract(halton235(static_cast<std::uint64_t>(n)) + shift);
        const glm::dvec3 c = p * toVoxel;
        const glm::ivec3 lo = glm::max(glm::ivec3(glm::ceil(c - r)), glm::ivec3(0));
        const glm::ivec3 hi = glm::min(glm::ivec3(glm::floor(c + r)), dimensions - 1);
        for (int z = lo.z; z <= hi.z; ++z) {
            for (int y = lo.y; y <= hi.y; ++y) {
                for (int x = lo.x; x <= hi.x; ++x) {
                    const glm::dvec3 d = (glm::dvec3(x, y, z) - c) / r;
                    const double q = glm::dot(d, d);
                    if (q >= 1.0)
                        continue;
                    const float w = static_cast<float>((1.0 - q) * (1.0 - q));
                    float& v = grid.values[grid.index(x, y, z)];
                    v = std::max(v, w);
                }
            }
        }
    }
    return grid;
}

void gaussianBlur(NoiseGrid& grid, double sigma) {
    if (!(sigma > 0.0))
        return;
    const int radius = static_cast<int>(std::ceil(3.0 * sigma));
    std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
    double sum = 0;
    for (int i = -radius; i <= radius; ++i) {
        const double w = std::exp(-0.5 * (i * i) / (sigma * sigma));
        kernel[static_cast<std::size_t>(i + radius)] = w;
        sum += w;
    }
    for (double& w : kernel)
        w /= sum;

    const glm::ivec3 dims = grid.dimensions;
    std::vector<double> line;
    std::vector<float> out(grid.values.size());
    for (int axis = 0; axis < 3; ++axis) {
        const int n = dims[axis];
        line.resize(static_cast<std::size_t>(n));
        const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
        for (int j = 0; j < dims[a2]; ++j) {
            for (int i = 0; i < dims[a1]; ++i) {
                glm::ivec3 at(0);
                at[a1] = i;
                at[a2] = j;
                for (int k = 0; k < n; ++k) {
                    at[axis] = k;
                    line[static_cast<std::size_t>(k)] = grid.values[grid.index(at.x, at.y, at.z)];
                }
                for (int k = 0; k < n; ++k) {
                    double v = 0;
                    for (int t = -radius; t <= radius; ++t) {
                        const int s = std::clamp(k + t, 0, n - 1);
                        v += kernel[static_cast<std::size_t>(t + radius)] *
                             line[static_cast<std::size_t>(s)];
                    }
                    at[axis] = k;
                    out[grid.index(at.x, at.y, at.z)] = static_cast<float>(v);
                }
            }
        }
        grid.values.swap(out);
    }
}

}  // namespace strata
