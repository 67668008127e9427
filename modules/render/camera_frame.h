#pragma once

#include <glm/glm.hpp>

#include "data/camera.h"
#include "data/fragment_list.h"
#include "gl/shader.h"
#include "gl/state.h"

namespace strata {

// What the shaders read of a camera for an image of `size`, derived in one place so that the
// capture's rasterisation (glsl/mesh/mesh.vert) and the ray caster's rays
// (glsl/raycast/volumes.glsl) agree exactly, and ray depth (glsl/util/ray.glsl) means the same in
// both:
// - worldToClip: Camera::projectionMatrix(aspect) * Camera::viewMatrix();
// - eye, viewDir: the ray origin (perspective; orthographic: the eye plane's centre) and the unit
//   view direction;
// - imageRight, imageUp: half the image's extent along the camera's right and up axes (the same
//   basis as glm::lookAt), at unit distance (perspective) or in world units (orthographic):
//   the ray through normalised device coordinates (x, y) is eye + x imageRight + y imageUp
//   (orthographic) or has direction viewDir + x imageRight + y imageUp (perspective);
// - clipDistances: the near and far planes.
struct CameraFrame {
    glm::dmat4 worldToClip{1.0};
    glm::dvec3 eye{0.0};
    glm::dvec3 viewDir{0.0, 0.0, -1.0};
    glm::dvec3 imageRight{1.0, 0.0, 0.0};
    glm::dvec3 imageUp{0.0, 1.0, 0.0};
    bool orthographic = false;
    glm::dvec2 clipDistances{0.1, 10000.0};

    static CameraFrame of(const Camera& camera, glm::ivec2 size);

    // Sets worldToClip, eyeWorld, viewDirWorld, orthographic, imageRightWorld, imageUpWorld and
    // clipDistances; uniforms a program does not have are left alone (GL ignores them).
    void setUniforms(const gl::Program& program) const;
};

// How a tile with targets of its own is drawn (docs/abuffer.md#tiles; exact tiles draw into the
// whole frame's targets instead). Where the GPU's viewport can hold the frame's whole grid, the
// tile keeps the frame's camera frame and the frame's viewport, moved by minus the tile's
// origin: every vertex lands where it lands untiled, shifted by whole pixels, but the rasterizer
// anchors its window coordinates and interpolation at the window's origin, so values round
// differently in their last bits (measured in docs/abuffer.md). A larger grid (7680 x 4320 with
// 16 samples is 30720 x 17280) is drawn with the projection narrowed to the tile and the tile's
// own viewport; there is no untiled frame to equal.
struct TileView {
    CameraFrame frame;  // worldToClip narrowed to the tile on a grid beyond the viewport
    glm::ivec2 viewportOrigin{0}, viewportSize{0};

    static TileView of(const Camera& camera, glm::ivec2 frameSize, const TileRect& tile,
                       const gl::ViewportLimits& limits);
    // The camera frame's uniforms and the viewport (after the framebuffer is bound).
    void apply(const gl::Program& program) const;
};

}  // namespace strata
