// The layered A-buffer (modules/render/layouts/layered.cpp): STRATA_MAX_DEPTH layers of one
// fragment per pixel in an RG32UI texture array, and a count per pixel. Included by
// abuffer/storage.glsl.
#ifndef STRATA_MAX_DEPTH
#error "STRATA_MAX_DEPTH must be defined"
#endif
layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTS) coherent buffer Counts { uint counts[]; };
layout(binding = STRATA_IMAGE_ABUFFER_LAYERS, rg32ui) uniform coherent uimage2DArray layers;

void storeFragment(ivec2 pixel, uvec2 f) {
    uint slot = atomicAdd(counts[pixelIndex(pixel)], 1u);
    if (slot >= uint(STRATA_MAX_DEPTH)) {
        atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
        return;
    }
    imageStore(layers, ivec3(pixel, int(slot)), uvec4(f, 0u, 0u));
}

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {
    uint count = counts[pixelIndex(pixel)];
    uint n = min(count, uint(STRATA_MAX_DEPTH));
    for (uint i = 0u; i < n; ++i) gather(imageLoad(layers, ivec3(pixel, int(i))).xy);
    // Fragments the layers had no room for are counted (the capture re-renders such frames
    // into a list, so this only happens when told not to).
    gatherUnstored(count - n);
}
#endif
