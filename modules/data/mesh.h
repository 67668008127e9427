#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "shared_vector.h"

namespace strata {

struct Bounds {
    glm::dvec3 min{std::numeric_limits<double>::infinity()};
    glm::dvec3 max{-std::numeric_limits<double>::infinity()};

    bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
    void extend(const glm::dvec3& p) {
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
    void extend(const Bounds& b) {
        if (b.empty())
            return;
        extend(b.min);
        extend(b.max);
    }
    glm::dvec3 center() const { return (min + max) * 0.5; }
    glm::dvec3 size() const { return max - min; }
    // The same corners (so std::optional<Bounds> compares too).
    friend bool operator==(const Bounds& a, const Bounds& b) {
        return a.min == b.min && a.max == b.max;
    }
};

// A triangle mesh in world coordinates with its material. Positions and normals are per vertex;
// colours and one scalar are optional per-vertex attributes (empty when absent).
struct Mesh {
    static constexpr std::string_view kDataTypeName = "Mesh";

    // Shared with copies until changed (SharedVector): a restyled copy holds no second mesh.
    SharedVector<glm::vec3> positions;
    SharedVector<glm::vec3> normals;     // same count as positions
    SharedVector<glm::vec4> colors;      // empty, or one per vertex
    SharedVector<float> scalars;         // empty, or one per vertex
    SharedVector<glm::uvec3> triangles;  // indices into positions

    // Material: the colour used where there are no vertex colours, and the opacity of the
    // whole mesh. Opacity 1 makes the mesh opaque (depth pre-pass, never stored as fragments).
    glm::vec3 color{0.8f, 0.8f, 0.8f};
    float opacity = 1.0f;

    Bounds bounds() const;
    bool isOpaque() const { return opacity >= 1.0f; }
    // Throws Error (prefixed with `who`) when attribute counts differ or an index is out of range.
    void validate(const std::string& who) const;
    // Area-weighted vertex normals from the triangles (replaces `normals`).
    void computeNormals();
};

}  // namespace strata
