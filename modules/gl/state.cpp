#include "state.h"

#include <string>

#include "core/error.h"

namespace strata::gl {

DepthPass::DepthPass(Settings settings) {
    depthTest_ = glIsEnabled(GL_DEPTH_TEST);
    glGetIntegerv(GL_DEPTH_FUNC, &depthFunc_);
    glGetBooleanv(GL_DEPTH_WRITEMASK, &depthMask_);
    cullFace_ = glIsEnabled(GL_CULL_FACE);
    blend_ = glIsEnabled(GL_BLEND);
    if (settings.depthTest)
        glEnable(GL_DEPTH_TEST);
    else
        glDisable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDepthMask(settings.depthWrite ? GL_TRUE : GL_FALSE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
}

DepthPass::~DepthPass() {
    if (depthTest_)
        glEnable(GL_DEPTH_TEST);
    else
        glDisable(GL_DEPTH_TEST);
    glDepthFunc(static_cast<GLenum>(depthFunc_));
    glDepthMask(depthMask_);
    if (cullFace_)
        glEnable(GL_CULL_FACE);
    else
        glDisable(GL_CULL_FACE);
    if (blend_)
        glEnable(GL_BLEND);
    else
        glDisable(GL_BLEND);
}

void DepthPass::setDepthWrite(bool write) {
    glDepthMask(write ? GL_TRUE : GL_FALSE);
}

void memoryBarrier(GLbitfield bits) {
    glMemoryBarrier(bits);
}

void finish() {
    glFinish();
}

void copyTexture(const Texture2D& from, const Texture2D& to, glm::ivec2 size) {
    copyTextureRegion(from, {0, 0}, to, {0, 0}, size);
}

void copyTextureRegion(const Texture2D& from, glm::ivec2 fromOrigin, const Texture2D& to,
                       glm::ivec2 toOrigin, glm::ivec2 size) {
    const glm::ivec2 fromEnd = fromOrigin + size, toEnd = toOrigin + size;
    if (glm::any(glm::lessThan(fromOrigin, glm::ivec2(0))) ||
        glm::any(glm::lessThan(toOrigin, glm::ivec2(0))) || fromEnd.x > from.width() ||
        fromEnd.y > from.height() || toEnd.x > to.width() || toEnd.y > to.height()) {
        throw Error("gl: copying " + std::to_string(size.x) + "x" + std::to_string(size.y) +
                    " pixels at (" + std::to_string(fromOrigin.x) + ", " +
                    std::to_string(fromOrigin.y) + ") of a " + std::to_string(from.width()) + "x" +
                    std::to_string(from.height()) + " texture to (" + std::to_string(toOrigin.x) +
                    ", " + std::to_string(toOrigin.y) + ") of a " + std::to_string(to.width()) +
                    "x" + std::to_string(to.height()) + " one");
    }
    glCopyImageSubData(from.id(), GL_TEXTURE_2D, 0, fromOrigin.x, fromOrigin.y, 0, to.id(),
                       GL_TEXTURE_2D, 0, toOrigin.x, toOrigin.y, 0, size.x, size.y, 1);
}

ScissorBox::ScissorBox(glm::ivec2 origin, glm::ivec2 size) {
    enabled_ = glIsEnabled(GL_SCISSOR_TEST);
    glGetIntegerv(GL_SCISSOR_BOX, box_);
    glEnable(GL_SCISSOR_TEST);
    glScissor(origin.x, origin.y, size.x, size.y);
}

ScissorBox::~ScissorBox() {
    glScissor(box_[0], box_[1], box_[2], box_[3]);
    if (!enabled_)
        glDisable(GL_SCISSOR_TEST);
}

void setViewport(glm::ivec2 origin, glm::ivec2 size) {
    glViewport(origin.x, origin.y, size.x, size.y);
}

ViewportLimits viewportLimits() {
    GLint dims[2] = {0, 0};
    GLfloat range[2] = {0.0f, 0.0f};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, dims);
    glGetFloatv(GL_VIEWPORT_BOUNDS_RANGE, range);
    return {{dims[0], dims[1]}, static_cast<int>(range[0]), static_cast<int>(range[1])};
}

void drawIndexedTriangles(GLsizei indexCount) {
    glDrawElements(GL_TRIANGLES, indexCount, GL_UNSIGNED_INT, nullptr);
}

int max3DTextureSize() {
    GLint size = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &size);
    return size;
}

}  // namespace strata::gl
