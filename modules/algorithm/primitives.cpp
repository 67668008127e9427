#include "primitives.h"

#include <cmath>

namespace strata {

Mesh uvSphere(const glm::dvec3& center, double radius, int slices, int stacks) {
    Mesh mesh;
    const double pi = 3.14159265358979323846;
    auto add = [&](const glm::dvec3& n) {
        mesh.positions.emplace_back(center + radius * n);
        mesh.normals.emplace_back(n);
    };
    add({0, 0, 1});  // north pole, index 0
    for (int i = 1; i < stacks; ++i) {
        const double theta = pi * i / stacks;
        for (int j = 0; j < slices; ++j) {
            const double phi = 2 * pi * j / slices;
            add({std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                 std::cos(theta)});
        }
    }
    add({0, 0, -1});  // south pole
    const auto ring = [&](int i, int j) {
        return static_cast<unsigned>(1 + (i - 1) * slices + (j % slices));
    };
    const auto south = static_cast<unsigned>(mesh.positions.size() - 1);
    for (int j = 0; j < slices; ++j) {
        mesh.triangles.push_back({0u, ring(1, j), ring(1, j + 1)});
        for (int i = 1; i < stacks - 1; ++i) {
            mesh.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
            mesh.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
        }
        mesh.triangles.push_back({ring(stacks - 1, j), south, ring(stacks - 1, j + 1)});
    }
    return mesh;
}

}  // namespace strata
