#pragma once

#include <epoxy/gl.h>

#include <glm/glm.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "gl/unique_name.h"

// RAII wrappers for GL objects, move-only, created with glCreate* (direct state access, GL 4.5).
// Default-constructed objects hold no GL name and touch no GL state, so processors can hold them
// as members before any context exists.

namespace strata::gl {

// "GL_RGBA32F", or "0x8814" for enums without a name here.
std::string glEnumName(GLenum value);
// Bytes of one pixel of client data in (format, type), e.g. (GL_RGBA, GL_FLOAT) -> 16.
// Throws Error for combinations it does not know.
std::size_t pixelBytes(GLenum format, GLenum type);
// Integer internal formats (GL_R32UI, ...) cannot be filtered linearly.
bool isIntegerFormat(GLenum internalFormat);

class Buffer {
public:
    Buffer() = default;
    explicit Buffer(std::size_t bytes, GLenum usage = GL_DYNAMIC_DRAW);

    // Replaces storage and contents (undefined contents when data is null). Buffers keep mutable
    // storage so that the A-buffer can grow them after an overflow.
    void allocate(std::size_t bytes, const void* data = nullptr);
    template <class T>
    void allocate(const std::vector<T>& items) {
        allocate(items.size() * sizeof(T), items.data());
    }
    std::size_t size() const { return size_; }
    GLenum usage() const { return usage_; }

    // Throw Error when [offset, offset + bytes) is outside the buffer.
    void upload(const void* data, std::size_t bytes, std::size_t offset = 0);
    void download(void* out, std::size_t bytes, std::size_t offset = 0) const;
    template <class T>
    std::vector<T> download() const {
        if (size_ % sizeof(T) != 0) {
            throw Error("Buffer: size " + std::to_string(size_) +
                        " is not a multiple of the element size " + std::to_string(sizeof(T)));
        }
        std::vector<T> out(size_ / sizeof(T));
        if (!out.empty())
            download(out.data(), size_);
        return out;
    }
    // Fills every 32-bit word with `value` (glClearNamedBufferData, GL_R32UI).
    void clear(std::uint32_t value = 0);

    void bindBase(GLenum target, GLuint index) const;
    void bindRange(GLenum target, GLuint index, std::size_t offset, std::size_t bytes) const;
    void bind(GLenum target) const;  // indirect draw/dispatch, pixel pack/unpack
    GLuint id() const { return id_.get(); }

private:
    UniqueName<DeleteBuffer> id_;
    std::size_t size_ = 0;
    GLenum usage_ = GL_DYNAMIC_DRAW;
};

class Texture2D {
public:
    Texture2D() = default;
    // Immutable storage (glTextureStorage2D); nearest filtering and clamp-to-edge, because most
    // 2D textures here are fetched per pixel. Throws Error if the driver refuses the size.
    Texture2D(int width, int height, GLenum internalFormat, int levels = 1);

    int width() const { return width_; }
    int height() const { return height_; }
    int levels() const { return levels_; }
    GLenum internalFormat() const { return internalFormat_; }
    GLuint id() const { return id_.get(); }

    void upload(GLenum format, GLenum type, const void* data);  // level 0, whole image
    template <class T>
    void upload(GLenum format, GLenum type, const std::vector<T>& data) {
        checkSize("upload", format, type, data.size() * sizeof(T));
        upload(format, type, static_cast<const void*>(data.data()));
    }
    void download(GLenum format, GLenum type, void* out, std::size_t bytes) const;
    template <class T>
    std::vector<T> download(GLenum format, GLenum type) const {
        const std::size_t bytes = byteSize(format, type);
        std::vector<T> out((bytes + sizeof(T) - 1) / sizeof(T));
        download(format, type, out.data(), out.size() * sizeof(T));
        return out;
    }
    // glClearTexImage on level 0; value null clears to zero.
    void clear(GLenum format, GLenum type, const void* value = nullptr);
    void clear(const glm::vec4& value);   // float and normalised formats
    void clear(const glm::uvec4& value);  // unsigned integer formats

    void bindImage(GLuint unit, GLenum access) const;  // level 0
    void bindTexture(GLuint unit) const;
    void setFilter(GLenum minFilter, GLenum magFilter);
    void setWrap(GLenum wrap);
    void generateMipmaps();

    // Bytes of the whole level 0 in client (format, type).
    std::size_t byteSize(GLenum format, GLenum type) const;

private:
    void checkSize(const char* what, GLenum format, GLenum type, std::size_t bytes) const;

    UniqueName<DeleteTexture> id_;
    int width_ = 0, height_ = 0, levels_ = 0;
    GLenum internalFormat_ = 0;
};

class Texture3D {
public:
    Texture3D() = default;
    // Immutable storage; linear filtering (nearest for integer formats) and clamp-to-edge,
    // because 3D textures here are volumes sampled along rays. `target` GL_TEXTURE_2D_ARRAY
    // makes a layered 2D texture (depth = layers) instead, as the layered A-buffer uses.
    Texture3D(int width, int height, int depth, GLenum internalFormat, int levels = 1,
              GLenum target = GL_TEXTURE_3D);

    int width() const { return width_; }
    int height() const { return height_; }
    int depth() const { return depth_; }
    int levels() const { return levels_; }
    GLenum internalFormat() const { return internalFormat_; }
    GLenum target() const { return target_; }
    GLuint id() const { return id_.get(); }

    void upload(GLenum format, GLenum type, const void* data);
    template <class T>
    void upload(GLenum format, GLenum type, const std::vector<T>& data) {
        checkSize("upload", format, type, data.size() * sizeof(T));
        upload(format, type, static_cast<const void*>(data.data()));
    }
    void download(GLenum format, GLenum type, void* out, std::size_t bytes) const;
    template <class T>
    std::vector<T> download(GLenum format, GLenum type) const {
        const std::size_t bytes = byteSize(format, type);
        std::vector<T> out((bytes + sizeof(T) - 1) / sizeof(T));
        download(format, type, out.data(), out.size() * sizeof(T));
        return out;
    }
    void clear(GLenum format, GLenum type, const void* value = nullptr);

    void bindImage(GLuint unit, GLenum access) const;  // level 0, all layers
    void bindTexture(GLuint unit) const;
    void setFilter(GLenum minFilter, GLenum magFilter);
    void setWrap(GLenum wrap);

    std::size_t byteSize(GLenum format, GLenum type) const;

private:
    void checkSize(const char* what, GLenum format, GLenum type, std::size_t bytes) const;

    UniqueName<DeleteTexture> id_;
    int width_ = 0, height_ = 0, depth_ = 0, levels_ = 0;
    GLenum internalFormat_ = 0;
    GLenum target_ = GL_TEXTURE_3D;
};

class Renderbuffer {
public:
    Renderbuffer() = default;
    Renderbuffer(int width, int height, GLenum internalFormat);

    int width() const { return width_; }
    int height() const { return height_; }
    GLenum internalFormat() const { return internalFormat_; }
    GLuint id() const { return id_.get(); }

private:
    UniqueName<DeleteRenderbuffer> id_;
    int width_ = 0, height_ = 0;
    GLenum internalFormat_ = 0;
};

// The GL name is created by the first attach or setDefaultSize(). The framebuffer does not own
// its attachments: keep them alive while it is used.
class Framebuffer {
public:
    Framebuffer() = default;

    void attachColor(const Texture2D& texture, int index = 0);
    void attachColor(const Renderbuffer& renderbuffer, int index = 0);
    // Depth, or depth and stencil for GL_DEPTH24_STENCIL8 / GL_DEPTH32F_STENCIL8.
    void attachDepth(const Texture2D& texture);
    void attachDepth(const Renderbuffer& renderbuffer);
    // Size for rendering without attachments (fragment shaders that only write buffers).
    void setDefaultSize(int width, int height);

    // Throws Error "Framebuffer: incomplete (GL_FRAMEBUFFER_INCOMPLETE_...)".
    void checkComplete() const;
    // Binds for drawing and reading and sets the viewport to the framebuffer's size, since a
    // stale viewport is the classic way to render into a corner of the target.
    void bind() const;
    static void bindDefault();

    void clearColor(int index, const glm::vec4& value);
    void clearColor(int index, const glm::uvec4& value);  // integer colour attachments
    void clearDepth(float depth = 1.0f);

    int width() const { return width_; }
    int height() const { return height_; }
    bool hasColor(int index) const;
    GLuint id() const { return id_.get(); }

private:
    void ensureName();
    void checkColorIndex(int index) const;
    void noteSize(int width, int height);
    void updateDrawBuffers();

    UniqueName<DeleteFramebuffer> id_;
    int width_ = 0, height_ = 0;
    std::uint32_t colorAttachments_ = 0;  // bit i: GL_COLOR_ATTACHMENTi is attached
    bool hasAttachment_ = false;
};

// Vertex layout for mesh drawing. The GL name is created on first use.
class VertexArray {
public:
    VertexArray() = default;

    void setVertexBuffer(GLuint binding, const Buffer& buffer, std::size_t offset,
                         std::size_t stride);
    // Float attribute (normalised integers too) read from `binding`; enables it.
    void setAttribute(GLuint index, GLuint binding, int components, GLenum type,
                      std::size_t relativeOffset, bool normalized = false);
    // Integer attribute (ivec/uvec in the shader); enables it.
    void setIntegerAttribute(GLuint index, GLuint binding, int components, GLenum type,
                             std::size_t relativeOffset);
    void setIndexBuffer(const Buffer& buffer);

    void bind() const;
    GLuint id() const;

private:
    GLuint name() const;

    // Mutable: a draw with no attributes still needs a bound VAO in core profile, and creating
    // it on first bind() keeps default construction free of GL.
    mutable UniqueName<DeleteVertexArray> id_;
};

}  // namespace strata::gl
