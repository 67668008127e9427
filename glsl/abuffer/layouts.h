// A-buffer overflow policies, sentinels and counters, shared by C++ and GLSL (plain #defines, valid
// in both).
#ifndef STRATA_ABUFFER_LAYOUTS_H
#define STRATA_ABUFFER_LAYOUTS_H

// The layouts themselves are registered in C++ (modules/render/abuffer.cpp), each with its
// GLSL file in glsl/abuffer/layouts/.

#define STRATA_OVERFLOW_NEAREST 0  // keep the nearest fragments, blend the rest into a tail
#define STRATA_OVERFLOW_MARK 1     // paint the pixel with the mark colour (the paper)

// Sentinel for "no node / no page".
#define STRATA_ABUFFER_END 0xFFFFFFFFu

// Words of the counters buffer.
#define STRATA_COUNTER_FRAGMENTS 0  // fragments (linked, counted) or pages (paged) allocated
#define STRATA_COUNTER_DROPPED 1    // fragments that found no room (capture must grow or fall back)
#define STRATA_COUNTER_OVERFLOW_PIXELS 2     // resolve: pixels over their per-pixel limit
#define STRATA_COUNTER_RESOLVED_FRAGMENTS 3  // resolve: fragments of all pixels
#define STRATA_COUNTER_COVERED_PIXELS 4      // resolve: pixels with at least one fragment
#define STRATA_COUNTER_MAX_COMPLEXITY 5      // resolve: the most fragments of one pixel
#define STRATA_COUNTER_WORDS 8

#endif
