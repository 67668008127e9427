// A-buffer layouts and overflow policies, shared by C++ and GLSL (plain #defines, valid in both).
#ifndef STRATA_ABUFFER_LAYOUTS_H
#define STRATA_ABUFFER_LAYOUTS_H

#define STRATA_LAYOUT_LINKED_LIST 0  // head per pixel -> single fragments, global counter
#define STRATA_LAYOUT_PAGED_LIST 1   // head per pixel -> pages of PAGE_SIZE fragments
#define STRATA_LAYOUT_LAYERED 2      // MAX_DEPTH layers of one fragment per pixel
#define STRATA_LAYOUT_COUNTED 3      // count pass, prefix sum, contiguous per-pixel runs

#define STRATA_OVERFLOW_NEAREST 0    // keep the nearest fragments, blend the rest into a tail
#define STRATA_OVERFLOW_MARK 1       // paint the pixel with the mark colour (the paper)

// Sentinel for "no node / no page".
#define STRATA_ABUFFER_END 0xFFFFFFFFu

// Words of the counters buffer.
#define STRATA_COUNTER_FRAGMENTS 0   // fragments (linked, counted) or pages (paged) allocated
#define STRATA_COUNTER_DROPPED 1     // fragments that found no room (capture must grow or fall back)
#define STRATA_COUNTER_OVERFLOW_PIXELS 2  // resolve: pixels over their per-pixel limit
#define STRATA_COUNTER_WORDS 4

#endif
