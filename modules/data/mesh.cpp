#include "mesh.h"

#include <string>
#include <utility>

#include "core/error.h"

namespace strata {

Bounds Mesh::bounds() const {
    Bounds b;
    for (const auto& p : positions)
        b.extend(glm::dvec3(p));
    return b;
}

void Mesh::validate(const std::string& who) const {
    const auto n = positions.size();
    auto fail = [&](const std::string& what) { throw Error(who + ": invalid mesh: " + what); };
    if (normals.size() != n) {
        fail(std::to_string(normals.size()) + " normals for " + std::to_string(n) + " vertices");
    }
    if (!colors.empty() && colors.size() != n) {
        fail(std::to_string(colors.size()) + " colours for " + std::to_string(n) + " vertices");
    }
    if (!scalars.empty() && scalars.size() != n) {
        fail(std::to_string(scalars.size()) + " scalars for " + std::to_string(n) + " vertices");
    }
    for (std::size_t t = 0; t < triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            if (triangles[t][k] >= n) {
                fail("triangle " + std::to_string(t) + " uses vertex " +
                     std::to_string(triangles[t][k]) + " of " + std::to_string(n));
            }
        }
    }
}

void Mesh::computeNormals() {
    // Read through const views: a copy's shared arrays stay shared (SharedVector).
    const auto& at = std::as_const(positions);
    std::vector<glm::dvec3> sum(at.size(), glm::dvec3(0.0));
    for (const auto& t : std::as_const(triangles)) {
        const glm::dvec3 a(at[t.x]), b(at[t.y]), c(at[t.z]);
        // The cross product's length is twice the area: larger triangles weigh more.
        const glm::dvec3 n = glm::cross(b - a, c - a);
        sum[t.x] += n;
        sum[t.y] += n;
        sum[t.z] += n;
    }
    std::vector<glm::vec3> out(sum.size());
    for (std::size_t i = 0; i < sum.size(); ++i) {
        const double len = glm::length(sum[i]);
        out[i] = len > 0 ? glm::vec3(sum[i] / len) : glm::vec3(0, 0, 1);
    }
    normals = std::move(out);
}

}  // namespace strata
