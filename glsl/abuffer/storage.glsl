// A-buffer storage as the capture and the resolve pass see it: the counters, the pixel index,
// then the layout's own file (STRATA_LAYOUT_FILE, from the layout's defines() in C++:
// glsl/abuffer/layouts/<layout>.glsl). A layout file declares its buffers and defines
//   void storeFragment(ivec2 pixel, uvec2 f)   the capture pass's store
//   void gatherPixel(ivec2 pixel)              under STRATA_GATHER, for the resolve: calls
//                                              gather(f) for every stored fragment of the
//                                              pixel and gatherUnstored(n) for those it counted
//                                              but had no room for
// Per-pixel arrays are indexed y * width + x.
#include "abuffer/fragment.glsl"
#include "util/bindings.h"

layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTERS) coherent buffer ABufferCounters {
    uint counters[STRATA_COUNTER_WORDS];
};

uniform ivec2 abufferSize;
uniform uint abufferCapacity;  // what the layout can hand out: nodes, pages, slots or fragments

uint pixelIndex(ivec2 pixel) { return uint(pixel.y) * uint(abufferSize.x) + uint(pixel.x); }

#ifdef STRATA_GATHER
void gather(uvec2 f);
void gatherUnstored(uint n);
#endif

#include STRATA_LAYOUT_FILE
