#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>
#include <string_view>

#include "core/json_format.h"
#include "data/camera.h"
#include "gl/objects.h"
#include "glsl/abuffer/layouts.h"

namespace strata {

enum class ABufferLayout {
    LinkedList = STRATA_LAYOUT_LINKED_LIST,
    PagedList = STRATA_LAYOUT_PAGED_LIST,
    Layered = STRATA_LAYOUT_LAYERED,
    Counted = STRATA_LAYOUT_COUNTED,
};
std::string_view layoutName(ABufferLayout layout);
ABufferLayout layoutFromName(const std::string& name);  // throws Error listing the four names

enum class OverflowPolicy { Nearest = STRATA_OVERFLOW_NEAREST, Mark = STRATA_OVERFLOW_MARK };

// The GPU storage of one A-buffer capture (see glsl/abuffer/storage.glsl for the layouts and
// glsl/abuffer/fragment.glsl for the 8-byte fragment). Which buffers exist depends on the layout:
//
//   layout      heads   counts  offsets  fragments                 pages
//   linkedList  yes     -       -        12-byte nodes, capacity   -
//   pagedList   yes     -       -        capacity pages x size     fill + next per page
//   layered     -       yes     -        (RG32UI 2D array texture, maxDepth layers)
//   counted     -       yes     yes      exactly the fragments     -
struct ABufferStorage {
    ABufferLayout layout = ABufferLayout::LinkedList;
    int pageSize = 8;
    int maxDepth = 64;
    glm::ivec2 size{0};
    std::uint32_t capacity = 0;   // nodes (linked), pages (paged), layers x pixels (layered), fragments (counted)
    std::uint32_t allocated = 0;  // nodes or pages handed out (linked, paged), fragments (counted)
    std::uint64_t fragments = 0;  // fragments stored
    // Fragments per pixel the resolve may keep (0: only its own limit). Set when a layered
    // capture fell back to a linked list, so the result keeps the nearest maxDepth per pixel.
    std::uint32_t perPixelLimit = 0;

    gl::Buffer counters;  // uint[STRATA_COUNTER_WORDS]
    gl::Buffer heads;
    gl::Buffer counts;
    gl::Buffer offsets;
    gl::Buffer storage;
    gl::Buffer pages;
    std::shared_ptr<gl::Texture3D> layers;  // layered: an RG32UI 2D array, one layer per slot

    // Bytes of GPU memory these buffers hold, and the part the stored fragments need.
    std::size_t bytesAllocated() const;
    std::size_t bytesUsed() const;
    // Binds every buffer of the layout at its STRATA_BINDING_ABUFFER_* point.
    void bind() const;
};

// Feedback from one frame's resolve to the next frame's capture (early fragment discarding):
// the compositor copies in the depth at which each pixel became opaque enough; while the camera
// moves, the collector discards fragments farther than that depth plus a margin.
struct EarlyDiscardState {
    std::shared_ptr<gl::Texture2D> depth;  // R32F ray depth, the capture's size
    bool valid = false;                    // a resolve wrote it since it was (re)made
};

// What the capture pass (FragmentCollector) hands to the resolve pass (HybridCompositor). It
// lives on the GPU and records the camera and image size it was captured with, so the
// compositor casts rays with exactly that camera.
//
// Depth everywhere is the distance t along the view ray, ray(t) = origin + t * direction, with
// the origin at the eye (perspective) or on the eye plane (orthographic): the space both mesh
// fragments and volume samples use, so that merging them is exact.
struct FragmentList {
    static constexpr std::string_view kDataTypeName = "FragmentList";

    Camera camera;
    glm::ivec2 size{0};

    // Opaque pre-pass: shaded opaque surfaces (RGBA32F, alpha 1 where covered, 0 elsewhere),
    // their ray depth (R32F, +infinity where none) and the depth buffer the capture tested
    // against (DEPTH_COMPONENT32F).
    std::shared_ptr<gl::Texture2D> opaqueColor;
    std::shared_ptr<gl::Texture2D> opaqueDepth;
    std::shared_ptr<gl::Texture2D> depthBuffer;

    // Transparent fragments; null when every mesh was opaque (the resolve then skips the
    // A-buffer entirely).
    std::shared_ptr<const ABufferStorage> abuffer;
    // Set when the collector's earlyDiscard is on: the compositor writes this frame's depths
    // into it for the next frame. Shared, mutable state between the two, on purpose.
    std::shared_ptr<EarlyDiscardState> earlyDiscard;
    OverflowPolicy overflow = OverflowPolicy::Nearest;
    glm::vec4 markColor{1.0f, 0.0f, 1.0f, 1.0f};

    // Capture figures for the statistics (meshes, triangles, fragments, bytes, retries, ...).
    Json statistics = Json::object();
};

}  // namespace strata
