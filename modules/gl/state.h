#pragma once
// The OpenGL calls processors need beyond objects.h and shader.h, so that no processor calls GL
// directly (issue 31): a raster state that restores what it changed when it ends (also when a
// pass throws), memory barriers, a wait for the GPU, whole-texture copies, an indexed draw, and
// a limit of the context.

#include <epoxy/gl.h>

#include "gl/objects.h"

namespace strata::gl {

// The fixed-function state of a rasterizing pass: the depth test (with GL_LESS), whether depth
// is written, no face culling, no blending. Sets it for the guard's lifetime and puts back the
// depth test, depth function, depth mask, culling and blending it found.
class DepthPass {
public:
    struct Settings {
        bool depthTest = true;
        bool depthWrite = true;
    };
    explicit DepthPass(Settings settings);
    ~DepthPass();
    DepthPass(const DepthPass&) = delete;
    DepthPass& operator=(const DepthPass&) = delete;

    // Changes the depth writes within the pass (the capture writes none).
    void setDepthWrite(bool write);

private:
    GLboolean depthTest_ = GL_FALSE;
    GLint depthFunc_ = GL_LESS;
    GLboolean depthMask_ = GL_TRUE;
    GLboolean cullFace_ = GL_FALSE;
    GLboolean blend_ = GL_FALSE;
};

// The scissor test on `origin`, `size` for the guard's lifetime (a tile drawn into the whole
// frame's targets); puts back the test and box it found.
class ScissorBox {
public:
    ScissorBox(glm::ivec2 origin, glm::ivec2 size);
    ~ScissorBox();
    ScissorBox(const ScissorBox&) = delete;
    ScissorBox& operator=(const ScissorBox&) = delete;

private:
    GLboolean enabled_ = GL_FALSE;
    GLint box_[4] = {0, 0, 0, 0};
};

// glMemoryBarrier: makes the writes of shaders so far visible to the uses `bits` name.
void memoryBarrier(GLbitfield bits);
// Waits until the GPU has finished everything issued so far (a safe point between bands).
void finish();
// Copies the `size` pixels at the origin of level 0 of `from` into `to`; throws Error when
// either is smaller.
void copyTexture(const Texture2D& from, const Texture2D& to, glm::ivec2 size);
// Copies the `size` pixels at `fromOrigin` of level 0 of `from` to `toOrigin` of `to`; throws
// Error when the rectangle leaves either.
void copyTextureRegion(const Texture2D& from, glm::ivec2 fromOrigin, const Texture2D& to,
                       glm::ivec2 toOrigin, glm::ivec2 size);
// glViewport (after Framebuffer::bind, which sets the framebuffer's whole size): a tile of a
// larger frame is drawn with the frame's viewport moved by minus the tile's origin.
void setViewport(glm::ivec2 origin, glm::ivec2 size);
// GL_MAX_VIEWPORT_DIMS and GL_VIEWPORT_BOUNDS_RANGE of the current context.
struct ViewportLimits {
    glm::ivec2 maxSize{0};
    int lowest = 0, highest = 0;  // the range a viewport's corners may lie in
};
ViewportLimits viewportLimits();
// Draws `indexCount` indices (unsigned int) of the bound vertex array as triangles.
void drawIndexedTriangles(GLsizei indexCount);
// GL_MAX_3D_TEXTURE_SIZE of the current context.
int max3DTextureSize();

}  // namespace strata::gl
