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
    if (size.x > from.width() || size.y > from.height() || size.x > to.width() ||
        size.y > to.height()) {
        throw Error("gl: copying " + std::to_string(size.x) + "x" + std::to_string(size.y) +
                    " pixels from a " + std::to_string(from.width()) + "x" +
                    std::to_string(from.height()) + " texture into a " +
                    std::to_string(to.width()) + "x" + std::to_string(to.height()) + " one");
    }
    glCopyImageSubData(from.id(), GL_TEXTURE_2D, 0, 0, 0, 0, to.id(), GL_TEXTURE_2D, 0, 0, 0, 0,
                       size.x, size.y, 1);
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
