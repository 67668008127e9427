#version 450 core
// Resolve: per pixel, gathers the stored fragments into a local array, sorts them by depth and
// composites them front to back with premultiplied colour, then the opaque surface from the
// pre-pass, then the background. Also writes the depth at which the pixel became (nearly)
// opaque and the pixel's fragment count.
//
// Variants (defines from C++): STRATA_LAYOUT_FILE (the layout's GLSL, with its parameters,
// from the layout's defines() in modules/render),
// STRATA_MAX_FRAGMENTS (the local array), STRATA_OVERFLOW (policy past that array),
// STRATA_SORT (0 only to measure what sorting costs), STRATA_INSERTION_SORT_MAX (lists up to
// this length use insertion sort, longer ones shell sort), STRATA_VOLUMES (volumes ray cast
// and merged with the fragments, glsl/raycast/merge.glsl; 0: none, and no ray-casting code),
// STRATA_DEEP (1: also write each pixel's samples for the deep output, below; 0 or undefined:
// none of that code, so the flat resolve is unchanged).

#define STRATA_GATHER
#include "abuffer/storage.glsl"
#include "util/bindings.h"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = STRATA_IMAGE_OPAQUE_COLOR, rgba32f) uniform readonly image2D opaqueColor;
layout(binding = STRATA_IMAGE_OPAQUE_DEPTH, r32f) uniform readonly image2D opaqueDepth;
layout(binding = STRATA_IMAGE_OUT_COLOR, rgba32f) uniform writeonly image2D outColor;
layout(binding = STRATA_IMAGE_OUT_DEPTH, r32f) uniform writeonly image2D outDepth;
layout(binding = STRATA_IMAGE_OUT_COMPLEXITY, r32ui) uniform writeonly uimage2D outComplexity;

uniform vec4 background;          // premultiplied
uniform vec4 markColor;           // premultiplied, for STRATA_OVERFLOW_MARK
uniform float terminationOpacity; // stop compositing once this opaque
uniform float depthOpacity;       // the output depth is where accumulated opacity reaches this
uniform bool hasFragments;        // false when the capture stored no transparent fragments
uniform ivec2 bandOrigin;         // this dispatch's first pixel (a followed run goes by bands)
uniform ivec2 tileOrigin;         // where this capture (a tile) lies on the frame's grid
uniform ivec2 frameSize;          // the frame's grid (abufferSize untiled)
uniform ivec2 targetOrigin;       // this capture's pixel 0 in the opaque targets
uniform uint keepLimit;           // fragments per pixel to keep (<= STRATA_MAX_FRAGMENTS)

#ifndef STRATA_DEEP
#define STRATA_DEEP 0
#endif
#if STRATA_DEEP
// The deep output (HybridCompositor's `deep` outport): besides compositing, every pixel
// appends its samples, front to back, in the order and with the values the composite used:
// each fragment as a point sample (z = zBack), each run of volume steps between two events as
// one volume sample [first step's start, last step's end] holding that run composited front to
// back from nothing, the overflow tail over its fragments' depth range, and the opaque surface
// (alpha 1). "Over" of the samples is the pixel before the background, which is no sample.
//
// A pixel reserves room for the most samples it can make (deepReserve below) with one
// atomicAdd, so no prefix sum and no second pass are needed; C++ sizes the buffer for the sum
// of the reservations, reads (first, count) per pixel and drops the unused room.
//
//   DeepPixels:  | used | overrun | first, count (pixel 0) | first, count (pixel 1) | ...
//   DeepSamples: | R G B A Z ZBack | R G B A Z ZBack | ...    (6 floats a sample)
layout(std430, binding = STRATA_BINDING_DEEP_SAMPLES) writeonly buffer DeepSamples {
    float deepSamples[];
};
layout(std430, binding = STRATA_BINDING_DEEP_PIXELS) buffer DeepPixels {
    uint deepUsed;     // samples reserved by all pixels (may pass deepCapacity: C++ grows)
    uint deepOverrun;  // 1: a pixel made more samples than it reserved (a logic error)
    uvec2 deepPixels[];
};
uniform uint deepCapacity;  // samples the buffer holds

uint deepFirst = 0u;
uint deepReserved = 0u;
uint deepCount = 0u;
float deepLastBack = 0.0;  // the last sample's zBack

void deepReserve(uint most) {
    deepReserved = most;
    deepFirst = atomicAdd(deepUsed, most);
}

void deepEmit(vec4 premultiplied, float z, float zBack) {
    if (deepCount >= deepReserved) {
        deepOverrun = 1u;
        return;
    }
    uint i = deepFirst + deepCount;
    ++deepCount;
    deepLastBack = zBack;
    if (i >= deepCapacity) return;  // deepUsed tells C++ to grow and resolve again
    uint at = 6u * i;
    deepSamples[at + 0u] = premultiplied.r;
    deepSamples[at + 1u] = premultiplied.g;
    deepSamples[at + 2u] = premultiplied.b;
    deepSamples[at + 3u] = premultiplied.a;
    deepSamples[at + 4u] = z;
    deepSamples[at + 5u] = zBack;
}

// The volume run being accumulated (merge.glsl): its composite from nothing and its extent.
// Only steps with material open or extend a run, so its extent is tight.
vec4 deepRun = vec4(0.0);
float deepRunFront = 0.0;
float deepRunBack = 0.0;
bool deepRunOpen = false;

void deepAddStep(vec3 color, float alpha, float t0, float t1) {
    if (!deepRunOpen) deepRunFront = t0;
    deepRunOpen = true;
    float w = (1.0 - deepRun.a) * alpha;
    deepRun += vec4(w * color, w);
    deepRunBack = t1;
}

void deepEndRun() {
    if (deepRunOpen) deepEmit(deepRun, deepRunFront, deepRunBack);
    deepRun = vec4(0.0);
    deepRunOpen = false;
}

// The overflow tail's depth range.
float tailNearest = uintBitsToFloat(0x7F800000u);
float tailFarthest = 0.0;
#endif

uvec2 kept[STRATA_MAX_FRAGMENTS];
uint keptCount = 0u;
uint total = 0u;
// Fragments that did not fit, blended approximately: their optical depths add up exactly (so
// the pixel's coverage is right); their colour is the opacity-weighted mean.
float tailOpticalDepth = 0.0;
vec3 tailColorSum = vec3(0.0);
float tailAlphaSum = 0.0;

void addToTail(uvec2 f) {
    vec4 c = fragmentColor(f);
#if STRATA_DEEP
    tailNearest = min(tailNearest, fragmentDepth(f));
    tailFarthest = max(tailFarthest, fragmentDepth(f));
#endif
    tailOpticalDepth += -log(max(1.0 - c.a, 1e-7));
    tailColorSum += c.a * c.rgb;
    tailAlphaSum += c.a;
}

void gather(uvec2 f) {
    ++total;
    if (keptCount < min(uint(STRATA_MAX_FRAGMENTS), keepLimit)) {
        kept[keptCount++] = f;
        return;
    }
#if STRATA_OVERFLOW == STRATA_OVERFLOW_NEAREST
    // Keep the nearest: the farthest of the kept and the new fragment goes to the tail.
    uint farthest = 0u;
    for (uint i = 1u; i < keptCount; ++i) {
        if (fragmentLess(kept[farthest], kept[i])) farthest = i;
    }
    if (fragmentLess(f, kept[farthest])) {
        addToTail(kept[farthest]);
        kept[farthest] = f;
    } else {
        addToTail(f);
    }
#endif
}

void gatherUnstored(uint n) { total += n; }

// Both sorts move elements through explicit temporaries and test the loop bound separately from
// the comparison: written as `for (; j > 0 && less(f, kept[j - 1]); --j)` Mesa's llvmpipe
// miscompiled the insertion sort (fragments came out duplicated).
void sortKept() {
#if STRATA_SORT
    if (keptCount <= uint(STRATA_INSERTION_SORT_MAX)) {
        for (int i = 1; i < int(keptCount); ++i) {
            uvec2 f = kept[i];
            int j = i - 1;
            while (j >= 0) {
                uvec2 g = kept[j];
                if (!fragmentLess(f, g)) break;
                kept[j + 1] = g;
                --j;
            }
            kept[j + 1] = f;
        }
    } else {
        // Shell sort with Ciura's gaps: O(n^1.3) in place, no extra memory.
        const int gaps[8] = int[8](701, 301, 132, 57, 23, 10, 4, 1);
        for (int g = 0; g < 8; ++g) {
            int gap = gaps[g];
            for (int i = gap; i < int(keptCount); ++i) {
                uvec2 f = kept[i];
                int j = i - gap;
                while (j >= 0) {
                    uvec2 h = kept[j];
                    if (!fragmentLess(f, h)) break;
                    kept[j + gap] = h;
                    j -= gap;
                }
                kept[j + gap] = f;
            }
        }
    }
#endif
}

#ifndef STRATA_VOLUMES
#define STRATA_VOLUMES 0
#endif
#if STRATA_VOLUMES > 0
#include "raycast/merge.glsl"
#endif

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy) + bandOrigin;
    if (any(greaterThanEqual(pixel, abufferSize))) return;

    vec4 opaque = imageLoad(opaqueColor, pixel + targetOrigin);
    float opaqueT = imageLoad(opaqueDepth, pixel + targetOrigin).r;
    if (hasFragments) gatherPixel(pixel);
    bool overflowed = total > keptCount;
    if (overflowed) atomicAdd(counters[STRATA_COUNTER_OVERFLOW_PIXELS], 1u);
    // The depth-complexity figures, so that the statistics need no download of the counts.
    if (total > 0u) {
        atomicAdd(counters[STRATA_COUNTER_RESOLVED_FRAGMENTS], total);
        atomicAdd(counters[STRATA_COUNTER_COVERED_PIXELS], 1u);
        atomicMax(counters[STRATA_COUNTER_MAX_COMPLEXITY], total);
    }
    sortKept();
#if STRATA_DEEP
    // Fragments, volume runs (at most one before each fragment, one each time the ray leaves
    // every volume, which takes an exit of its own each time, and one at the end), the tail and
    // the opaque surface.
    deepReserve(STRATA_VOLUMES > 0 ? 2u * keptCount + uint(STRATA_VOLUMES) + 3u : keptCount + 2u);
#endif

    vec4 sum = vec4(0.0);  // premultiplied, front to back
    float depth = opaqueT;
    bool depthFound = false;
#if STRATA_VOLUMES > 0
    compositeWithVolumes(pixel, opaqueT, sum, depth, depthFound);
#else
    for (uint i = 0u; i < keptCount && sum.a < terminationOpacity; ++i) {
        float t = fragmentDepth(kept[i]);
        // An appended capture's opaque surfaces may hide fragments stored before them.
        if (t >= opaqueT) break;
        vec4 c = fragmentColor(kept[i]);
        float w = (1.0 - sum.a) * c.a;
        sum += vec4(w * c.rgb, w);
#if STRATA_DEEP
        deepEmit(vec4(c.rgb * c.a, c.a), t, t);
#endif
        if (!depthFound && sum.a >= depthOpacity) {
            depth = t;
            depthFound = true;
        }
    }
#endif
    if (tailAlphaSum > 0.0 && sum.a < terminationOpacity) {
        float a = 1.0 - exp(-tailOpticalDepth);
        float w = (1.0 - sum.a) * a;
        sum += vec4(w * tailColorSum / tailAlphaSum, w);
#if STRATA_DEEP
        // Where the flat composite puts the tail: behind every sample so far (with volumes, a
        // run may end behind the tail's nearest fragment), so the pixel stays tidy.
        float tailFront = max(tailNearest, deepLastBack);
        deepEmit(a * vec4(tailColorSum / tailAlphaSum, 1.0), tailFront,
                 max(tailFarthest, tailFront));
#endif
    }
    sum += (1.0 - sum.a) * opaque;
#if STRATA_DEEP
    if (opaque.a > 0.0) deepEmit(opaque, opaqueT, opaqueT);
    deepPixels[pixelIndex(pixel)] = uvec2(deepFirst, min(deepCount, deepReserved));
#endif
    sum += (1.0 - sum.a) * background;
#if STRATA_OVERFLOW == STRATA_OVERFLOW_MARK
    if (overflowed) sum = markColor;
#endif

    imageStore(outColor, pixel, sum);
    imageStore(outDepth, pixel, vec4(depth));
    imageStore(outComplexity, pixel, uvec4(total));
}
