#version 450 core
// Appending to a counted A-buffer: the new counts include the upstream fragments and the
// prefix sum gave each pixel a run for both. This pass copies each pixel's upstream run to the
// front of its new run and moves the pixel's write offset past it, so the store pass appends
// the new fragments behind.

#include "util/bindings.h"

layout(local_size_x = 256) in;

layout(std430, binding = STRATA_BINDING_ABUFFER_OFFSETS) buffer Offsets { uint offsets[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) writeonly buffer Fragments { uvec2 fragments[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_UPSTREAM_COUNTS) readonly buffer UpCounts { uint upCounts[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_UPSTREAM_OFFSETS) readonly buffer UpOffsets { uint upOffsets[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_UPSTREAM_FRAGMENTS) readonly buffer UpFragments { uvec2 upFragments[]; };

uniform uint count;

void main() {
    uint p = gl_GlobalInvocationID.x;
    if (p >= count) return;
    uint n = upCounts[p];
    uint from = upOffsets[p] - n;  // upstream offsets point past their runs
    uint to = offsets[p];
    for (uint i = 0u; i < n; ++i) fragments[to + i] = upFragments[from + i];
    offsets[p] = to + n;
}
