#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "data/transfer_function.h"

namespace strata::bench {

// The analytic volume of strata_bench_peer's scene, also ray cast alone by strata_bench_volume:
// five Gaussians times a ripple (1 + 0.3 sin 12x sin 12y sin 12z, with phases) on [-1, 1]^3.
inline float analyticField(glm::dvec3 u) {
    struct Blob {
        glm::dvec3 c;
        double s, w;
    };
    static const Blob blobs[] = {{{-0.35, -0.2, 0.0}, 0.32, 1.0},
                                 {{0.35, -0.15, 0.1}, 0.3, 0.9},
                                 {{0.0, 0.35, -0.1}, 0.3, 0.95},
                                 {{0.05, 0.0, 0.4}, 0.25, 0.7},
                                 {{0.0, -0.05, -0.4}, 0.25, 0.75}};
    double f = 0.0;
    for (const Blob& b : blobs) {
        const glm::dvec3 d = u - b.c;
        f += b.w * std::exp(-glm::dot(d, d) / (2.0 * b.s * b.s));
    }
    f *= 1.0 +
         0.3 * std::sin(12.0 * u.x + 1.0) * std::sin(12.0 * u.y + 2.0) * std::sin(12.0 * u.z + 3.0);
    return static_cast<float>(f);
}

// Its transfer function: clear below 0.08, opacity 0.05 per reference length at the top.
inline TransferFunction analyticTransferFunction() {
    TransferFunction tf;
    tf.range = {0.0, 2.2};
    tf.points = {{0.0, {0.1, 0.2, 0.6, 0.0}},   {0.08, {0.1, 0.3, 0.8, 0.0}},
                 {0.3, {0.2, 0.6, 0.9, 0.004}}, {0.6, {0.5, 0.9, 0.5, 0.008}},
                 {1.0, {1.0, 0.8, 0.3, 0.015}}, {1.6, {1.0, 0.4, 0.2, 0.03}},
                 {2.2, {1.0, 0.9, 0.9, 0.05}}};
    return tf;
}

}  // namespace strata::bench
