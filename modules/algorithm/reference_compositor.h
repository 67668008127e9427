#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace strata {

// Double-precision reference for the resolve pass: what a pixel's colour must be, given its
// fragments. Tests compare the GPU A-buffer with it.
struct ReferenceFragment {
    double depth;      // ray depth t
    glm::dvec3 color;  // straight (not premultiplied) RGB in [0, 1]
    double alpha;      // opacity in [0, 1]
};

// How the GPU stores a fragment colour: RGBA, 8-bit unorm each (GLSL packUnorm4x8). Returns
// the stored value and, for tie-breaking, the packed 32-bit word.
glm::dvec4 quantizeUnorm8(const glm::dvec4& color);
std::uint32_t packUnorm4x8(const glm::dvec4& color);

struct ReferencePixel {
    glm::dvec4 color;    // premultiplied RGBA
    double opaqueDepth;  // +inf when nothing opaque
};

// Sorts by depth (equal depths by packed colour, as the GPU does, so coplanar fragments give
// one answer whatever the draw order) and composites front to back:
//   C += (1 - A) * a * c,  A += (1 - A) * a
// Fragments at or behind `opaqueDepth` are hidden; then the opaque colour (premultiplied,
// alpha 1, or alpha 0 for none), then the premultiplied background.
glm::dvec4 compositeReference(std::vector<ReferenceFragment> fragments,
                              const glm::dvec4& opaqueColor, double opaqueDepth,
                              const glm::dvec4& background);

// The same, with the fragment colours quantised as the GPU stores them.
glm::dvec4 compositeReferenceQuantized(std::vector<ReferenceFragment> fragments,
                                       const glm::dvec4& opaqueColor, double opaqueDepth,
                                       const glm::dvec4& background);

}  // namespace strata

namespace strata {
// The overflow policy `nearest` in double precision: the nearest `limit` fragments are
// composited exactly; the rest become one tail fragment behind them whose opacity is
// 1 - prod(1 - a) (so coverage is exact) and whose colour is the opacity-weighted mean.
glm::dvec4 compositeReferenceNearest(std::vector<ReferenceFragment> fragments, std::size_t limit,
                                     const glm::dvec4& opaqueColor, double opaqueDepth,
                                     const glm::dvec4& background, bool quantize);
}  // namespace strata
