// The test layout "testSlots" (tests/gl/test_layout_plugin.cpp): TEST_SLOTS slots per pixel in
// one storage buffer and a count per pixel.
layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTS) coherent buffer Counts { uint counts[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) buffer Slots { uvec2 slots[]; };

void storeFragment(ivec2 pixel, uvec2 f) {
    uint p = pixelIndex(pixel);
    uint slot = atomicAdd(counts[p], 1u);
    if (slot >= uint(TEST_SLOTS)) {
        atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
        return;
    }
    slots[p * uint(TEST_SLOTS) + slot] = f;
}

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {
    uint p = pixelIndex(pixel);
    uint n = min(counts[p], uint(TEST_SLOTS));
    for (uint i = 0u; i < n; ++i) gather(slots[p * uint(TEST_SLOTS) + i]);
}
#endif
