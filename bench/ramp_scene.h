#pragma once
// The analytic ramp-slab scene of strata_bench_volume --only accuracy, strata_bench_accuracy and
// tests/gl/test_volume.cpp: a slab over ray depth t in [6, 14] whose opacity per reference length
// rises linearly from a0 (back) to a1 (front), between a front quad (t = 5) and a back quad
// (t = 15), with a tilted transparent quad through it.

#include <cmath>
#include <memory>

#include "../tests/gl/volume_fixture.h"

namespace strata::bench {

struct Ramp {
    double h = 0.5, a0 = 0.02, a1 = 0.8, scale = 0.1;
    glm::dvec3 color{0.2, 0.5, 0.8};
    std::shared_ptr<Volume> volume(double rate) const {
        auto v = test::makeVolume({8, 8, 17}, {-1.75, -1.75, -4.0}, glm::dvec3(h),
                                  [](int, int, int k) { return float(k); });
        return test::styled(v, test::rampStyle({0.0, 16.0}, color, a0, a1, rate, scale));
    }
    // Optical depth from the front face (t = 6) to t.
    double depthTo(double t) const {
        auto F = [](double w) { return w - w * std::log(w); };
        auto G = [&](double u) { return -F(1.0 - a0 - (a1 - a0) * u) / (a1 - a0); };
        const double u = (14.0 - t) / 8.0;
        return scale / h * 8.0 * (G(1.0) - G(u));
    }
};

inline const glm::dvec3 kFront(0.7, 0.2, 0.1), kBack(0.1, 0.3, 0.6), kTilted(0.9, 0.8, 0.1);

inline std::shared_ptr<Mesh> tiltedQuad() {
    // z = 0.6 x + 0.3 y: the fragment's depth varies over the image, inside the slab.
    auto mesh = std::make_shared<Mesh>();
    const glm::vec3 n = glm::normalize(glm::vec3(-0.6f, -0.3f, 1.0f));
    for (glm::vec2 c : {glm::vec2(-1.3f, -1.3f), glm::vec2(1.3f, -1.3f), glm::vec2(1.3f, 1.3f),
                        glm::vec2(-1.3f, 1.3f)}) {
        mesh->positions.emplace_back(c, 0.6f * c.x + 0.3f * c.y);
        mesh->normals.push_back(n);
    }
    mesh->triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh->color = glm::vec3(kTilted);
    mesh->opacity = 0.45f;
    return mesh;
}

}  // namespace strata::bench
