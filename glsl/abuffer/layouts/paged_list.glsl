// The paged list (modules/render/layouts/paged_list.cpp): a head per pixel and linked pages of
// STRATA_PAGE_SIZE fragments from one global counter. Included by abuffer/storage.glsl.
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

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {
    for (uint page = heads[pixelIndex(pixel)]; page != STRATA_ABUFFER_END; page = pages[page].y) {
        uint fill = min(pages[page].x, uint(STRATA_PAGE_SIZE));
        for (uint i = 0u; i < fill; ++i) gather(fragments[page * uint(STRATA_PAGE_SIZE) + i]);
    }
}
#endif
