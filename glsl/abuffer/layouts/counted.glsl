// The counted A-buffer (modules/render/layouts/counted.cpp): a count per pixel, and after the
// prefix sum (abuffer/prefix_sum.comp) contiguous per-pixel runs. Included by
// abuffer/storage.glsl; STRATA_COUNT_PASS selects the count pass's store.
layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTS) coherent buffer Counts { uint counts[]; };
// Before the store pass: where each pixel's run starts (exclusive prefix sum of the counts).
// The store pass bumps it, so afterwards it is where the run ends.
layout(std430, binding = STRATA_BINDING_ABUFFER_OFFSETS) coherent buffer Offsets { uint offsets[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) buffer Fragments { uvec2 fragments[]; };

#ifdef STRATA_COUNT_PASS
void storeFragment(ivec2 pixel, uvec2 f) { atomicAdd(counts[pixelIndex(pixel)], 1u); }
#else
void storeFragment(ivec2 pixel, uvec2 f) {
    uint index = atomicAdd(offsets[pixelIndex(pixel)], 1u);
    fragments[index] = f;
}
#endif

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {
    uint p = pixelIndex(pixel);
    uint end = offsets[p];
    uint begin = end - counts[p];
    for (uint i = begin; i < end; ++i) gather(fragments[i]);
}
#endif
