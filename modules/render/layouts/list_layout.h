#pragma once

#include "render/abuffer.h"

namespace strata {

// Storage of the two list layouts: a head per pixel and a global buffer of units (nodes or
// pages) handed out through the fragment counter; pages also keep a fill count and a next page.
class ListStorage : public ABuffer {
public:
    void bind() const override;
    std::size_t bytesAllocated() const override;

    gl::Buffer heads;             // uint per pixel: first node or page, STRATA_ABUFFER_END if none
    gl::Buffer storage;           // the nodes or the pages' fragments
    gl::Buffer pages;             // paged: uvec2 per page (fill, next); empty for the linked list
    std::uint32_t allocated = 0;  // units handed out
};

// What the linked and the paged list share: units kept from frame to frame and grown ahead
// (GrowingCapacity), a capture that retries with more units when fragments found no room,
// and continuing an upstream list (same heads, same units, same counter).
class ListLayout : public ABufferLayout {
public:
    std::shared_ptr<const ABuffer> capture(const CaptureFrame& frame) override;

    // At most this many re-renders per frame (the first retry already allocates what the
    // failed pass counted, plus headroom).
    static constexpr int kMaxRetries = 3;

protected:
    virtual std::shared_ptr<ListStorage> storageFor(const CaptureFrame& frame) = 0;
    virtual std::size_t unitBytes() const = 0;    // bytes of one unit in `storage`
    virtual std::size_t unitWords() const = 0;    // words of one unit in `pages` (0: none)
    virtual double fragmentsPerUnit() const = 0;  // for the first guess
    virtual const char* unitName() const = 0;     // "nodes", "pages"
    // Units this frame needs after a pass that dropped `dropped` fragments with `counted` units
    // handed out (the counter keeps counting past the end).
    virtual double neededUnits(std::uint32_t capacity, std::uint32_t counted, std::uint32_t dropped,
                               std::size_t pixels) const = 0;
    // Fragments the units hold after the capture.
    virtual std::uint64_t storedFragments(const ListStorage& storage) const = 0;

private:
    GrowingCapacity capacity_;
};

}  // namespace strata
