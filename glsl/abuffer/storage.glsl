// A-buffer storage, one layout per shader variant (STRATA_LAYOUT, from C++), and the capture
// pass's store function. Per-pixel arrays are indexed y * width + x.
#include "abuffer/fragment.glsl"
#include "util/bindings.h"

#ifndef STRATA_LAYOUT
#error "STRATA_LAYOUT must be defined"
#endif

layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTERS) coherent buffer ABufferCounters {
    uint counters[STRATA_COUNTER_WORDS];
};

uniform ivec2 abufferSize;
uniform uint abufferCapacity;  // fragments (linked, layered: per layer pixels x depth) or pages

uint pixelIndex(ivec2 pixel) { return uint(pixel.y) * uint(abufferSize.x) + uint(pixel.x); }

#if STRATA_LAYOUT == STRATA_LAYOUT_LINKED_LIST
struct Node {
    uint color;
    uint depth;
    uint next;
};
layout(std430, binding = STRATA_BINDING_ABUFFER_HEADS) coherent buffer Heads { uint heads[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) buffer Nodes { Node nodes[]; };

void storeFragment(ivec2 pixel, uvec2 f) {
    uint index = atomicAdd(counters[STRATA_COUNTER_FRAGMENTS], 1u);
    if (index >= abufferCapacity) {
        // The counter keeps counting, so the collector learns how much it needs.
        atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
        return;
    }
    uint previous = atomicExchange(heads[pixelIndex(pixel)], index);
    nodes[index] = Node(f.x, f.y, previous);
}

#elif STRATA_LAYOUT == STRATA_LAYOUT_PAGED_LIST
#ifndef STRATA_PAGE_SIZE
#error "STRATA_PAGE_SIZE must be defined"
#endif
layout(std430, binding = STRATA_BINDING_ABUFFER_HEADS) coherent buffer Heads { uint heads[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) buffer Fragments { uvec2 fragments[]; };
// Per page: x = slots handed out (may run past the page size), y = the next (older) page.
layout(std430, binding = STRATA_BINDING_ABUFFER_PAGES) coherent buffer Pages { uvec2 pages[]; };

// Lock-free: a fragment takes a slot in the pixel's newest page with one atomicAdd; when the
// page is full (or there is none) it allocates a page, takes a slot in it before anyone can see
// it, links it behind the current head and publishes it with a compare-and-swap. A failed swap
// means another fragment of this pixel published a page first; the unpublished page is
// abandoned (a few bytes) and the fragment retries on the new head. No invocation ever waits on
// another, so concurrent fragments of one pixel can neither deadlock, lose a fragment nor share
// a slot.
void storeFragment(ivec2 pixel, uvec2 f) {
    uint p = pixelIndex(pixel);
    // Every failed round means another fragment of this pixel made progress; the bound only
    // guards against a driver bug, and what it drops is counted, never silent.
    for (int round = 0; round < 65536; ++round) {
        uint head = atomicAdd(heads[p], 0u);
        if (head != STRATA_ABUFFER_END) {
            uint slot = atomicAdd(pages[head].x, 1u);
            if (slot < uint(STRATA_PAGE_SIZE)) {
                fragments[head * uint(STRATA_PAGE_SIZE) + slot] = f;
                return;
            }
        }
        uint page = atomicAdd(counters[STRATA_COUNTER_FRAGMENTS], 1u);
        if (page >= abufferCapacity) {
            atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
            return;
        }
        uint slot = atomicAdd(pages[page].x, 1u);
        atomicExchange(pages[page].y, head);
        memoryBarrierBuffer();
        if (atomicCompSwap(heads[p], head, page) == head) {
            fragments[page * uint(STRATA_PAGE_SIZE) + slot] = f;
            return;
        }
    }
    atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
}

#elif STRATA_LAYOUT == STRATA_LAYOUT_LAYERED
#ifndef STRATA_MAX_DEPTH
#error "STRATA_MAX_DEPTH must be defined"
#endif
layout(std430, binding = STRATA_BINDING_ABUFFER_COUNTS) coherent buffer Counts { uint counts[]; };
// The paper's layered 2D texture: layer k holds the k-th fragment of every pixel. A texture
// array (rather than a storage buffer) also escapes the storage-block size limit, which
// 800 x 800 x 128 layers x 8 bytes would exceed on many drivers.
layout(binding = STRATA_IMAGE_ABUFFER_LAYERS, rg32ui) uniform coherent uimage2DArray layers;

void storeFragment(ivec2 pixel, uvec2 f) {
    uint p = pixelIndex(pixel);
    uint slot = atomicAdd(counts[p], 1u);
    if (slot >= uint(STRATA_MAX_DEPTH)) {
        atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
        return;
    }
    imageStore(layers, ivec3(pixel, int(slot)), uvec4(f, 0u, 0u));
}

#elif STRATA_LAYOUT == STRATA_LAYOUT_COUNTED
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

#else
#error "unknown STRATA_LAYOUT"
#endif
