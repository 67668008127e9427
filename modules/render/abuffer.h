#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/json_format.h"
#include "data/fragment_list.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/timer_query.h"

namespace strata {

// The A-buffer of the rendering layer: one implementation per layout (modules/render/layouts/,
// one C++ file each, with one GLSL file each in glsl/abuffer/layouts/ holding its storage
// declarations, its store function for the capture pass and its gather function for the
// resolve pass). FragmentCollector and HybridCompositor only pick a layout by name and hand it
// their settings; everything a layout does on the GPU is in its two files.
//
// Adding a layout: write a class deriving from ABufferLayout (and its ABuffer), its GLSL file
// defining storeFragment(pixel, f) and, under STRATA_GATHER, gatherPixel(pixel), and register
// it (ABufferLayouts::add; the built-in ones are listed in abuffer.cpp).

// A whole-number parameter a layout declares (pagedList's pageSize, layered's maxDepth): the
// collector has one property per parameter of every registered layout, made from this, and
// hands their values to the layouts in ABufferSettings. A layout with a new parameter touches
// only its own file.
struct ABufferParameter {
    std::string name;  // the collector's property identifier, unique among all layouts
    std::string displayName;
    int defaultValue = 0;
    int minValue = 0;
    int maxValue = 0;
    std::string help;
};

// What the collector's properties say about the storage's shape: every layout parameter's
// value by name; each layout reads its own. A layout object is made for one set of these (they
// change its shaders).
struct ABufferSettings {
    std::map<std::string, int> values;

    // The value of parameter `name`, or its declared default when not given; a name no layout
    // declares is a programming error (std::logic_error).
    int get(const std::string& name) const;
    bool operator==(const ABufferSettings&) const = default;
};

// GPU bytes allocated during one frame (the collector's bytesAllocatedThisFrame): every
// allocation the capture makes goes through here, so a camera move can be checked to allocate
// nothing.
class GpuAllocations {
public:
    void reset() { bytes_ = 0; }
    std::size_t bytes() const { return bytes_; }
    void add(std::size_t bytes) { bytes_ += bytes; }
    // (Re)allocates `buffer` only when its size is not `bytes` already.
    void ensureBytes(gl::Buffer& buffer, std::size_t bytes);
    // At least one word; every word set to `value` (cleared every call, allocated as above).
    void ensureWords(gl::Buffer& buffer, std::size_t words, std::uint32_t value);

private:
    std::size_t bytes_ = 0;
};

// The GPU storage of one capture: what the resolve reads. Immutable once captured; the
// collector hands it downstream in the FragmentList and may reuse it the next frame when
// nothing else holds it.
class ABuffer {
public:
    virtual ~ABuffer() = default;

    // The registered name of the layout that stored these fragments.
    virtual std::string_view layout() const = 0;
    // Defines that select the layout's GLSL in the capture and resolve shaders:
    // STRATA_LAYOUT_FILE and the layout's parameters (page size, depth).
    virtual std::vector<gl::ShaderDefine> defines() const = 0;
    // Binds the counters and every buffer or image of the layout at its STRATA_* point.
    virtual void bind() const = 0;
    // GPU bytes these buffers hold, and the part the stored fragments need.
    virtual std::size_t bytesAllocated() const = 0;
    virtual std::size_t bytesUsed() const = 0;

    glm::ivec2 size{0};
    std::uint32_t capacity = 0;   // the shaders' abufferCapacity: what the layout can hand out
    std::uint64_t fragments = 0;  // fragments stored
    // Fragments per pixel the resolve may keep (0: only its own limit). Set when a layered
    // capture fell back to a linked list, so the result keeps the nearest maxDepth per pixel.
    std::uint32_t perPixelLimit = 0;
    gl::Buffer counters;  // uint[STRATA_COUNTER_WORDS]
};

// One frame's capture, as the collector sets it up for the layout.
struct CaptureFrame {
    glm::ivec2 size{0};
    // Continue this capture (FragmentCollector's append inport): same layout and defines.
    const ABuffer* upstream = nullptr;
    // The collector's last output, which this frame replaces: storage held only by the
    // layout and by it may be reused.
    const ABuffer* lastOutput = nullptr;
    // About how many fragments this capture will store (0: unknown); a growing layout sizes
    // its first pass for it. Without a figure and without a last frame, it starts from
    // fragmentsPerPixel.
    std::uint64_t expectedFragments = 0;
    double fragmentsPerPixel = 4.0;
    // A pixel with more fragments than a per-pixel limit: nearest keeps the nearest (the
    // layered layout captures such a frame again into a list), mark paints it.
    OverflowPolicy overflow = OverflowPolicy::Nearest;
    // Draws the transparent meshes into `storage` with the capture program of its defines (plus
    // STRATA_COUNT_PASS when countPass), after binding it; leaves a memory barrier behind.
    std::function<void(const ABuffer& storage, bool countPass)> draw;
    GpuAllocations* allocations = nullptr;
    gl::GpuTimers* timers = nullptr;  // the layout names its passes: capture, count, store, ...
    Json* stats = nullptr;            // retries, grown, shrunk, fallback, ...
};

// A layout: allocates, grows and shrinks its storage, captures a frame into it, and says how
// its shaders are built. Made by ABufferLayouts::create for one set of settings; it keeps its
// storage and growth state from frame to frame for as long as it lives.
class ABufferLayout {
public:
    virtual ~ABufferLayout() = default;
    virtual std::string_view name() const = 0;
    // The defines of the storage this layout captures into (see ABuffer::defines).
    virtual std::vector<gl::ShaderDefine> defines() const = 0;
    // Captures one frame. Throws Error "FragmentCollector: ..." when the GPU cannot hold it.
    virtual std::shared_ptr<const ABuffer> capture(const CaptureFrame& frame) = 0;
    // Lets go of the storage kept for the next frame (another layout is in use now); the
    // programs and the growth state stay.
    virtual void release() = 0;
};

struct ABufferLayoutInfo {
    std::string name;
    std::string help;  // one line for the layout property's help text
    std::function<std::unique_ptr<ABufferLayout>(const ABufferSettings&)> create;
    std::vector<ABufferParameter> parameters;  // what it reads from ABufferSettings
};

// The registered layouts, built-in ones first.
class ABufferLayouts {
public:
    // Throws Error if the name is taken or empty, or a parameter's name is taken by another
    // layout's parameter or its default lies outside its range.
    static void add(ABufferLayoutInfo info);
    static std::vector<std::string> names();
    // Every registered layout's parameters, in registration order.
    static std::vector<ABufferParameter> parameters();
    // "linkedList: ...; pagedList: ..." for the layout property.
    static std::string help();
    // Throws Error "unknown A-buffer layout 'x' (layouts: a, b, ...)".
    static std::unique_ptr<ABufferLayout> create(const std::string& name,
                                                 const ABufferSettings& settings);
};

// Defines for a resolve with no A-buffer at all (every mesh opaque): a gather that finds
// nothing, and no storage bound.
std::vector<gl::ShaderDefine> noFragmentsDefines();

// A capture that does not fit the GPU: more storage than its largest storage block, or fragments
// that found no room after every retry. The collector renders such a frame as smaller tiles
// instead (a tile needs storage in proportion to its pixels).
class ABufferFull : public Error {
public:
    using Error::Error;
};

// ---- Helpers the layouts share ----

// The GPU's limit on one shader storage block; throws ABufferFull "FragmentCollector: the <layout>
// A-buffer needs N bytes, more than the GPU's largest storage block (M bytes); ...".
void checkStorageBlock(std::string_view layout, std::size_t bytes);
// The GPU's largest storage block, lowered by the environment variable STRATA_STORAGE_BLOCK (a
// byte count: to see tiles take over on a small frame, or to stand in for a smaller GPU).
std::size_t maxStorageBlockBytes();

// The counters after the capture's passes (waits for the GPU).
std::array<std::uint32_t, STRATA_COUNTER_WORDS> readCounters(const gl::Buffer& counters);
// Copies the first `bytes` of `from` to `to` on the GPU.
void copyBuffer(const gl::Buffer& from, gl::Buffer& to, std::size_t bytes);

// `kept` when it has this size and nobody but the layout and the collector's last output holds
// it; a new T otherwise. Its buffers keep their sizes; its figures start over.
template <class T>
std::shared_ptr<T> reusable(std::shared_ptr<T>& kept, const CaptureFrame& frame) {
    const long holders = 1 + (kept && frame.lastOutput == kept.get() ? 1 : 0);
    if (!kept || kept->size != frame.size || kept.use_count() > holders)
        kept = std::make_shared<T>();
    kept->size = frame.size;
    kept->capacity = 0;
    kept->fragments = 0;
    kept->perPixelLimit = 0;
    return kept;
}

// The size policy of a global buffer that the capture fills through a counter (linked and
// paged lists): units (nodes or pages) kept from frame to frame, grown ahead after a frame
// that filled most of them, shrunk after a while of using much less.
class GrowingCapacity {
public:
    // The units for this frame's first pass: the kept figure, or the first guess.
    std::uint32_t units(double firstGuess, std::uint64_t expected, std::uint32_t maxUnits);
    // After a pass that dropped fragments: the units to retry with (estimated need plus
    // headroom, at most maxUnits).
    std::uint32_t retry(double neededUnits, std::uint32_t maxUnits);
    // After the frame: grow ahead or shrink for the next one (sets stats "grown"/"shrunk").
    void settle(std::uint32_t used, std::uint32_t maxUnits, Json& stats);

private:
    std::uint32_t capacity_ = 0;
    int lowUseFrames_ = 0;  // consecutive frames that used less than a quarter
};

}  // namespace strata
