#pragma once

#include <glm/glm.hpp>

#include "data/mesh.h"

namespace strata {

// A closed UV sphere: `slices` around the axis, `stacks` from pole to pole, one vertex per
// pole, normals pointing outwards, counter-clockwise seen from outside.
// Triangles: 2 * slices * (stacks - 1).
Mesh uvSphere(const glm::dvec3& center, double radius, int slices, int stacks);

}  // namespace strata
