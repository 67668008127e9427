#version 450 core
// Exclusive prefix sum of the per-pixel fragment counts (the counted layout): one work group
// walks the array in chunks of 1024, scanning each chunk in shared memory (Hillis-Steele) and
// carrying the running total. The grand total lands in the fragment counter. A single group is
// plenty for image-sized arrays: the pass reads and writes each count once.

#include "util/bindings.h"
#include "abuffer/layouts.h"

layout(local_size_x = 1024) in;

layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTERS) buffer ABufferCounters {
    uint counters[STRATA_COUNTER_WORDS];
};
layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTS) readonly buffer Counts { uint counts[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_OFFSETS) writeonly buffer Offsets { uint offsets[]; };

uniform uint count;

shared uint scratch[1024];

void main() {
    uint local = gl_LocalInvocationID.x;
    uint carry = 0u;
    for (uint base = 0u; base < count; base += 1024u) {
        uint i = base + local;
        uint value = i < count ? counts[i] : 0u;
        scratch[local] = value;
        barrier();
        for (uint offset = 1u; offset < 1024u; offset <<= 1) {
            uint add = local >= offset ? scratch[local - offset] : 0u;
            barrier();
            scratch[local] += add;
            barrier();
        }
        // scratch holds the inclusive scan of this chunk.
        if (i < count) offsets[i] = carry + scratch[local] - value;
        uint chunkTotal = scratch[1023];
        barrier();
        carry += chunkTotal;
    }
    if (local == 0u) counters[STRATA_COUNTER_FRAGMENTS] = carry;
}
