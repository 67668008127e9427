#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <string>

#include "core/json_format.h"
#include "data/camera.h"
#include "data/mesh.h"
#include "gl/objects.h"
#include "glsl/abuffer/layouts.h"

namespace strata {

enum class OverflowPolicy { Nearest = STRATA_OVERFLOW_NEAREST, Mark = STRATA_OVERFLOW_MARK };

// The GPU storage of one capture: modules/render/abuffer.h, one implementation per layout.
class ABuffer;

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
//
// Supersampling (the collector's samples): `size` is the capture's grid, samplesPerAxis times
// the output image's width and height; every texture and the A-buffer are at that size, and the
// compositor resolves each sub-sample exactly before averaging them to imageSize().
struct FragmentList {
    static constexpr std::string_view kDataTypeName = "FragmentList";

    Camera camera;
    glm::ivec2 size{0};      // of the capture: imageSize() * samplesPerAxis
    int samplesPerAxis = 1;  // sub-samples per pixel: samplesPerAxis squared

    glm::ivec2 imageSize() const { return size / samplesPerAxis; }

    // The collector's clip box in world coordinates (empty: off). Only what lies inside it is
    // rendered: mesh fragments (in the opaque pre-pass and the capture) and the volumes' rays,
    // which the ray caster cuts to the box. The box is half-open, min <= p < max on every
    // axis, so that a point on a face two boxes share belongs to exactly one of them (the
    // bricks of `strata run --distribute data`).
    Bounds clipBox;

    // Opaque pre-pass: shaded opaque surfaces (RGBA32F, alpha 1 where covered, 0 elsewhere),
    // their ray depth (R32F, +infinity where none) and the depth buffer the capture tested
    // against (DEPTH_COMPONENT32F).
    std::shared_ptr<gl::Texture2D> opaqueColor;
    std::shared_ptr<gl::Texture2D> opaqueDepth;
    std::shared_ptr<gl::Texture2D> depthBuffer;

    // Transparent fragments; null when every mesh was opaque (the resolve then skips the
    // A-buffer entirely).
    std::shared_ptr<const ABuffer> abuffer;
    // Set when the collector's earlyDiscard is on: the compositor writes this frame's depths
    // into it for the next frame. Shared, mutable state between the two, on purpose.
    std::shared_ptr<EarlyDiscardState> earlyDiscard;
    OverflowPolicy overflow = OverflowPolicy::Nearest;
    glm::vec4 markColor{1.0f, 0.0f, 1.0f, 1.0f};

    // Capture figures for the statistics (meshes, triangles, fragments, bytes, retries, ...).
    Json statistics = Json::object();
};

}  // namespace strata
