#pragma once

#include <vector>

#include "camera.h"
#include "mesh.h"

namespace strata {

// The camera that frames `bounds` in an image of aspect `aspect` (width / height), keeping the
// view direction and up vector: it looks at the box's centre from the distance (perspective)
// or with the height (orthographic) at which every corner of the box lies inside the view with
// `margin` (a fraction of the half extents, 0.05: 5 %) to spare, and the clip planes hold the
// whole box. An empty box returns the camera unchanged.
Camera fitCamera(const Camera& camera, const Bounds& bounds, double aspect, double margin = 0.05);

// Whether any part of `bounds` can lie inside the camera's view (its frustum between the clip
// planes): a conservative test of the box's corners against each plane, so a box reported
// invisible is certainly outside.
bool boundsInView(const Camera& camera, const Bounds& bounds, double aspect);

// The outline of `bounds` as the camera shows it in an image of `size` pixels: the convex hull
// of its eight projected corners, in pixels (x right, y down from the top-left corner), in hull
// order. Empty when the box is empty or a corner lies at or behind the eye plane
// (the outline would be unbounded).
std::vector<glm::dvec2> screenOutline(const Camera& camera, const Bounds& bounds, glm::ivec2 size);

// Whether the rectangle [min, max] (pixels) and the convex polygon `outline` overlap (touching
// edges count; an empty outline overlaps nothing).
bool rectangleMeetsOutline(glm::dvec2 min, glm::dvec2 max, const std::vector<glm::dvec2>& outline);

}  // namespace strata
