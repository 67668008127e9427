#include "gl/objects.h"

#include <algorithm>
#include <sstream>

namespace strata::gl {

namespace {

std::string sizeText(int width, int height) {
    return std::to_string(width) + "x" + std::to_string(height);
}

std::string sizeText(int width, int height, int depth) {
    return sizeText(width, height) + "x" + std::to_string(depth);
}

bool isDepthStencilFormat(GLenum internalFormat) {
    return internalFormat == GL_DEPTH24_STENCIL8 || internalFormat == GL_DEPTH32F_STENCIL8;
}

bool isDepthFormat(GLenum internalFormat) {
    switch (internalFormat) {
        case GL_DEPTH_COMPONENT16:
        case GL_DEPTH_COMPONENT24:
        case GL_DEPTH_COMPONENT32:
        case GL_DEPTH_COMPONENT32F:
        case GL_DEPTH24_STENCIL8:
        case GL_DEPTH32F_STENCIL8:
            return true;
        default:
            return false;
    }
}

void checkRange(const char* who, const char* what, std::size_t bytes, std::size_t offset,
                std::size_t size) {
    if (offset > size || bytes > size - offset) {
        throw Error(std::string(who) + ": " + what + " of " + std::to_string(bytes) +
                    " bytes at offset " + std::to_string(offset) + " exceeds its size " +
                    std::to_string(size));
    }
}

GLuint createTexture(GLenum target) {
    GLuint id = 0;
    glCreateTextures(target, 1, &id);
    return id;
}

// glTextureStorage* reports a refused size or format only through glGetError, which would
// also swallow other code's errors; the allocated width tells the same without that.
bool hasStorage(GLuint texture, int width) {
    GLint allocated = 0;
    glGetTextureLevelParameteriv(texture, 0, GL_TEXTURE_WIDTH, &allocated);
    return allocated == width;
}

}  // namespace

std::string glEnumName(GLenum value) {
    switch (value) {
#define STRATA_GL_NAME(name) \
    case name:               \
        return #name;
        STRATA_GL_NAME(GL_R8)
        STRATA_GL_NAME(GL_R16F)
        STRATA_GL_NAME(GL_R32F)
        STRATA_GL_NAME(GL_R32UI)
        STRATA_GL_NAME(GL_R32I)
        STRATA_GL_NAME(GL_RG8)
        STRATA_GL_NAME(GL_RG16F)
        STRATA_GL_NAME(GL_RG32F)
        STRATA_GL_NAME(GL_RG32UI)
        STRATA_GL_NAME(GL_RGB8)
        STRATA_GL_NAME(GL_RGB16F)
        STRATA_GL_NAME(GL_RGB32F)
        STRATA_GL_NAME(GL_RGBA8)
        STRATA_GL_NAME(GL_RGBA16F)
        STRATA_GL_NAME(GL_RGBA32F)
        STRATA_GL_NAME(GL_RGBA32UI)
        STRATA_GL_NAME(GL_DEPTH_COMPONENT16)
        STRATA_GL_NAME(GL_DEPTH_COMPONENT24)
        STRATA_GL_NAME(GL_DEPTH_COMPONENT32)
        STRATA_GL_NAME(GL_DEPTH_COMPONENT32F)
        STRATA_GL_NAME(GL_DEPTH24_STENCIL8)
        STRATA_GL_NAME(GL_DEPTH32F_STENCIL8)
        STRATA_GL_NAME(GL_RED)
        STRATA_GL_NAME(GL_RG)
        STRATA_GL_NAME(GL_RGB)
        STRATA_GL_NAME(GL_RGBA)
        STRATA_GL_NAME(GL_RED_INTEGER)
        STRATA_GL_NAME(GL_RG_INTEGER)
        STRATA_GL_NAME(GL_RGBA_INTEGER)
        STRATA_GL_NAME(GL_DEPTH_COMPONENT)
        STRATA_GL_NAME(GL_DEPTH_STENCIL)
        STRATA_GL_NAME(GL_UNSIGNED_BYTE)
        STRATA_GL_NAME(GL_UNSIGNED_SHORT)
        STRATA_GL_NAME(GL_UNSIGNED_INT)
        STRATA_GL_NAME(GL_INT)
        STRATA_GL_NAME(GL_FLOAT)
        STRATA_GL_NAME(GL_HALF_FLOAT)
        STRATA_GL_NAME(GL_FRAMEBUFFER_COMPLETE)
        STRATA_GL_NAME(GL_FRAMEBUFFER_UNDEFINED)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_MISSING_ATTACHMENT)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_DRAW_BUFFER)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_READ_BUFFER)
        STRATA_GL_NAME(GL_FRAMEBUFFER_UNSUPPORTED)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_MULTISAMPLE)
        STRATA_GL_NAME(GL_FRAMEBUFFER_INCOMPLETE_LAYER_TARGETS)
#undef STRATA_GL_NAME
        default: {
            std::ostringstream out;
            out << "0x" << std::hex << value;
            return out.str();
        }
    }
}

std::size_t pixelBytes(GLenum format, GLenum type) {
    // Packed types hold a whole pixel.
    switch (type) {
        case GL_UNSIGNED_SHORT_5_6_5:
        case GL_UNSIGNED_SHORT_4_4_4_4:
        case GL_UNSIGNED_SHORT_5_5_5_1:
            return 2;
        case GL_UNSIGNED_INT_8_8_8_8:
        case GL_UNSIGNED_INT_8_8_8_8_REV:
        case GL_UNSIGNED_INT_2_10_10_10_REV:
        case GL_UNSIGNED_INT_10F_11F_11F_REV:
        case GL_UNSIGNED_INT_5_9_9_9_REV:
        case GL_UNSIGNED_INT_24_8:
            return 4;
        case GL_FLOAT_32_UNSIGNED_INT_24_8_REV:
            return 8;
        default:
            break;
    }
    std::size_t components = 0;
    switch (format) {
        case GL_RED:
        case GL_GREEN:
        case GL_BLUE:
        case GL_RED_INTEGER:
        case GL_GREEN_INTEGER:
        case GL_BLUE_INTEGER:
        case GL_DEPTH_COMPONENT:
        case GL_STENCIL_INDEX:
            components = 1;
            break;
        case GL_RG:
        case GL_RG_INTEGER:
            components = 2;
            break;
        case GL_RGB:
        case GL_BGR:
        case GL_RGB_INTEGER:
        case GL_BGR_INTEGER:
            components = 3;
            break;
        case GL_RGBA:
        case GL_BGRA:
        case GL_RGBA_INTEGER:
        case GL_BGRA_INTEGER:
            components = 4;
            break;
        default:
            break;
    }
    std::size_t componentBytes = 0;
    switch (type) {
        case GL_UNSIGNED_BYTE:
        case GL_BYTE:
            componentBytes = 1;
            break;
        case GL_UNSIGNED_SHORT:
        case GL_SHORT:
        case GL_HALF_FLOAT:
            componentBytes = 2;
            break;
        case GL_UNSIGNED_INT:
        case GL_INT:
        case GL_FLOAT:
            componentBytes = 4;
            break;
        default:
            break;
    }
    if (components == 0 || componentBytes == 0) {
        throw Error("pixelBytes: unsupported pixel format " + glEnumName(format) + " with type " +
                    glEnumName(type));
    }
    return components * componentBytes;
}

bool isIntegerFormat(GLenum internalFormat) {
    switch (internalFormat) {
        case GL_R8I:
        case GL_R8UI:
        case GL_R16I:
        case GL_R16UI:
        case GL_R32I:
        case GL_R32UI:
        case GL_RG8I:
        case GL_RG8UI:
        case GL_RG16I:
        case GL_RG16UI:
        case GL_RG32I:
        case GL_RG32UI:
        case GL_RGB8I:
        case GL_RGB8UI:
        case GL_RGB16I:
        case GL_RGB16UI:
        case GL_RGB32I:
        case GL_RGB32UI:
        case GL_RGBA8I:
        case GL_RGBA8UI:
        case GL_RGBA16I:
        case GL_RGBA16UI:
        case GL_RGBA32I:
        case GL_RGBA32UI:
        case GL_RGB10_A2UI:
            return true;
        default:
            return false;
    }
}

// ---- Buffer ----------------------------------------------------------------------------------

Buffer::Buffer(std::size_t bytes, GLenum usage) : usage_(usage) {
    allocate(bytes);
}

void Buffer::allocate(std::size_t bytes, const void* data) {
    if (!id_) {
        GLuint id = 0;
        glCreateBuffers(1, &id);
        id_ = UniqueName<DeleteBuffer>(id);
    }
    glNamedBufferData(id_.get(), static_cast<GLsizeiptr>(bytes), data, usage_);
    // A refused allocation (GL_OUT_OF_MEMORY) leaves the old size; an A-buffer that believes it
    // grew would write past the end.
    GLint64 allocated = -1;
    glGetNamedBufferParameteri64v(id_.get(), GL_BUFFER_SIZE, &allocated);
    if (allocated != static_cast<GLint64>(bytes)) {
        size_ = allocated > 0 ? static_cast<std::size_t>(allocated) : 0;
        throw Error("Buffer: cannot allocate " + std::to_string(bytes) + " bytes (driver out of " +
                    "memory or over its limit)");
    }
    size_ = bytes;
}

void Buffer::upload(const void* data, std::size_t bytes, std::size_t offset) {
    checkRange("Buffer", "upload", bytes, offset, size_);
    if (bytes == 0)
        return;
    glNamedBufferSubData(id_.get(), static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes),
                         data);
}

void Buffer::download(void* out, std::size_t bytes, std::size_t offset) const {
    checkRange("Buffer", "download", bytes, offset, size_);
    if (bytes == 0)
        return;
    glGetNamedBufferSubData(id_.get(), static_cast<GLintptr>(offset),
                            static_cast<GLsizeiptr>(bytes), out);
}

void Buffer::clear(std::uint32_t value) {
    if (size_ % 4 != 0) {
        throw Error("Buffer: clear() fills 32-bit words, size " + std::to_string(size_) +
                    " is not a multiple of 4");
    }
    if (size_ == 0)
        return;
    glClearNamedBufferData(id_.get(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &value);
}

void Buffer::bindBase(GLenum target, GLuint index) const {
    if (!id_)
        throw Error("Buffer: bindBase() of a buffer that was never allocated");
    glBindBufferBase(target, index, id_.get());
}

void Buffer::bindRange(GLenum target, GLuint index, std::size_t offset, std::size_t bytes) const {
    if (!id_)
        throw Error("Buffer: bindRange() of a buffer that was never allocated");
    checkRange("Buffer", "bindRange", bytes, offset, size_);
    glBindBufferRange(target, index, id_.get(), static_cast<GLintptr>(offset),
                      static_cast<GLsizeiptr>(bytes));
}

void Buffer::bind(GLenum target) const {
    if (!id_)
        throw Error("Buffer: bind() of a buffer that was never allocated");
    glBindBuffer(target, id_.get());
}

// ---- Texture2D -------------------------------------------------------------------------------

Texture2D::Texture2D(int width, int height, GLenum internalFormat, int levels)
    : width_(width), height_(height), levels_(levels), internalFormat_(internalFormat) {
    if (width <= 0 || height <= 0 || levels <= 0) {
        throw Error("Texture2D: invalid size " + sizeText(width, height) + " with " +
                    std::to_string(levels) + " levels");
    }
    id_ = UniqueName<DeleteTexture>(createTexture(GL_TEXTURE_2D));
    glTextureStorage2D(id_.get(), levels, internalFormat, width, height);
    if (!hasStorage(id_.get(), width)) {
        GLint maxSize = 0;
        glGetIntegerv(GL_MAX_TEXTURE_SIZE, &maxSize);
        throw Error("Texture2D: cannot allocate " + sizeText(width, height) + " " +
                    glEnumName(internalFormat) + " (GL_MAX_TEXTURE_SIZE " +
                    std::to_string(maxSize) + ")");
    }
    setFilter(GL_NEAREST, GL_NEAREST);
    setWrap(GL_CLAMP_TO_EDGE);
}

std::size_t Texture2D::byteSize(GLenum format, GLenum type) const {
    return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) *
           pixelBytes(format, type);
}

void Texture2D::checkSize(const char* what, GLenum format, GLenum type, std::size_t bytes) const {
    if (!id_)
        throw Error(std::string("Texture2D: ") + what + " of an empty texture");
    const std::size_t needed = byteSize(format, type);
    if (bytes < needed) {
        throw Error(std::string("Texture2D: ") + what + " of " + sizeText(width_, height_) + " " +
                    glEnumName(format) + "/" + glEnumName(type) + " needs " +
                    std::to_string(needed) + " bytes, got " + std::to_string(bytes));
    }
}

void Texture2D::upload(GLenum format, GLenum type, const void* data) {
    if (!id_)
        throw Error("Texture2D: upload of an empty texture");
    glTextureSubImage2D(id_.get(), 0, 0, 0, width_, height_, format, type, data);
}

void Texture2D::download(GLenum format, GLenum type, void* out, std::size_t bytes) const {
    checkSize("download", format, type, bytes);
    glGetTextureImage(id_.get(), 0, format, type, static_cast<GLsizei>(bytes), out);
}

void Texture2D::clear(GLenum format, GLenum type, const void* value) {
    if (!id_)
        throw Error("Texture2D: clear of an empty texture");
    glClearTexImage(id_.get(), 0, format, type, value);
}

void Texture2D::clear(const glm::vec4& value) {
    if (isIntegerFormat(internalFormat_)) {
        throw Error("Texture2D: clear(vec4) of integer format " + glEnumName(internalFormat_) +
                    ", use clear(uvec4)");
    }
    clear(isDepthFormat(internalFormat_) ? GL_DEPTH_COMPONENT : GL_RGBA, GL_FLOAT, &value[0]);
}

void Texture2D::clear(const glm::uvec4& value) {
    if (!isIntegerFormat(internalFormat_)) {
        throw Error("Texture2D: clear(uvec4) of non-integer format " + glEnumName(internalFormat_) +
                    ", use clear(vec4)");
    }
    clear(GL_RGBA_INTEGER, GL_UNSIGNED_INT, &value[0]);
}

void Texture2D::bindImage(GLuint unit, GLenum access) const {
    if (!id_)
        throw Error("Texture2D: bindImage() of an empty texture");
    glBindImageTexture(unit, id_.get(), 0, GL_FALSE, 0, access, internalFormat_);
}

void Texture2D::bindTexture(GLuint unit) const {
    if (!id_)
        throw Error("Texture2D: bindTexture() of an empty texture");
    glBindTextureUnit(unit, id_.get());
}

void Texture2D::setFilter(GLenum minFilter, GLenum magFilter) {
    if (!id_)
        throw Error("Texture2D: setFilter() of an empty texture");
    glTextureParameteri(id_.get(), GL_TEXTURE_MIN_FILTER, static_cast<GLint>(minFilter));
    glTextureParameteri(id_.get(), GL_TEXTURE_MAG_FILTER, static_cast<GLint>(magFilter));
}

void Texture2D::setWrap(GLenum wrap) {
    if (!id_)
        throw Error("Texture2D: setWrap() of an empty texture");
    glTextureParameteri(id_.get(), GL_TEXTURE_WRAP_S, static_cast<GLint>(wrap));
    glTextureParameteri(id_.get(), GL_TEXTURE_WRAP_T, static_cast<GLint>(wrap));
}

void Texture2D::generateMipmaps() {
    if (!id_)
        throw Error("Texture2D: generateMipmaps() of an empty texture");
    glGenerateTextureMipmap(id_.get());
}

// ---- Texture3D -------------------------------------------------------------------------------

Texture3D::Texture3D(int width, int height, int depth, GLenum internalFormat, int levels,
                     GLenum target)
    : width_(width),
      height_(height),
      depth_(depth),
      levels_(levels),
      internalFormat_(internalFormat),
      target_(target) {
    if (width <= 0 || height <= 0 || depth <= 0 || levels <= 0) {
        throw Error("Texture3D: invalid size " + sizeText(width, height, depth) + " with " +
                    std::to_string(levels) + " levels");
    }
    id_ = UniqueName<DeleteTexture>(createTexture(target));
    glTextureStorage3D(id_.get(), levels, internalFormat, width, height, depth);
    if (!hasStorage(id_.get(), width)) {
        GLint maxSize = 0;
        glGetIntegerv(
            target == GL_TEXTURE_3D ? GL_MAX_3D_TEXTURE_SIZE : GL_MAX_ARRAY_TEXTURE_LAYERS,
            &maxSize);
        throw Error("Texture3D: cannot allocate " + sizeText(width, height, depth) + " " +
                    glEnumName(internalFormat) +
                    (target == GL_TEXTURE_3D ? " (GL_MAX_3D_TEXTURE_SIZE "
                                             : " (GL_MAX_ARRAY_TEXTURE_LAYERS ") +
                    std::to_string(maxSize) + ")");
    }
    const GLenum filter = isIntegerFormat(internalFormat) ? GL_NEAREST : GL_LINEAR;
    setFilter(filter, filter);
    setWrap(GL_CLAMP_TO_EDGE);
}

std::size_t Texture3D::byteSize(GLenum format, GLenum type) const {
    return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) *
           static_cast<std::size_t>(depth_) * pixelBytes(format, type);
}

void Texture3D::checkSize(const char* what, GLenum format, GLenum type, std::size_t bytes) const {
    if (!id_)
        throw Error(std::string("Texture3D: ") + what + " of an empty texture");
    const std::size_t needed = byteSize(format, type);
    if (bytes < needed) {
        throw Error(std::string("Texture3D: ") + what + " of " + sizeText(width_, height_, depth_) +
                    " " + glEnumName(format) + "/" + glEnumName(type) + " needs " +
                    std::to_string(needed) + " bytes, got " + std::to_string(bytes));
    }
}

void Texture3D::upload(GLenum format, GLenum type, const void* data) {
    if (!id_)
        throw Error("Texture3D: upload of an empty texture");
    glTextureSubImage3D(id_.get(), 0, 0, 0, 0, width_, height_, depth_, format, type, data);
}

void Texture3D::download(GLenum format, GLenum type, void* out, std::size_t bytes) const {
    checkSize("download", format, type, bytes);
    glGetTextureImage(id_.get(), 0, format, type, static_cast<GLsizei>(bytes), out);
}

void Texture3D::clear(GLenum format, GLenum type, const void* value) {
    if (!id_)
        throw Error("Texture3D: clear of an empty texture");
    glClearTexImage(id_.get(), 0, format, type, value);
}

void Texture3D::bindImage(GLuint unit, GLenum access) const {
    if (!id_)
        throw Error("Texture3D: bindImage() of an empty texture");
    glBindImageTexture(unit, id_.get(), 0, GL_TRUE, 0, access, internalFormat_);
}

void Texture3D::bindTexture(GLuint unit) const {
    if (!id_)
        throw Error("Texture3D: bindTexture() of an empty texture");
    glBindTextureUnit(unit, id_.get());
}

void Texture3D::setFilter(GLenum minFilter, GLenum magFilter) {
    if (!id_)
        throw Error("Texture3D: setFilter() of an empty texture");
    glTextureParameteri(id_.get(), GL_TEXTURE_MIN_FILTER, static_cast<GLint>(minFilter));
    glTextureParameteri(id_.get(), GL_TEXTURE_MAG_FILTER, static_cast<GLint>(magFilter));
}

void Texture3D::setWrap(GLenum wrap) {
    if (!id_)
        throw Error("Texture3D: setWrap() of an empty texture");
    glTextureParameteri(id_.get(), GL_TEXTURE_WRAP_S, static_cast<GLint>(wrap));
    glTextureParameteri(id_.get(), GL_TEXTURE_WRAP_T, static_cast<GLint>(wrap));
    glTextureParameteri(id_.get(), GL_TEXTURE_WRAP_R, static_cast<GLint>(wrap));
}

// ---- Renderbuffer ----------------------------------------------------------------------------

Renderbuffer::Renderbuffer(int width, int height, GLenum internalFormat)
    : width_(width), height_(height), internalFormat_(internalFormat) {
    if (width <= 0 || height <= 0)
        throw Error("Renderbuffer: invalid size " + sizeText(width, height));
    GLuint id = 0;
    glCreateRenderbuffers(1, &id);
    id_ = UniqueName<DeleteRenderbuffer>(id);
    glNamedRenderbufferStorage(id, internalFormat, width, height);
    GLint allocated = 0;
    glGetNamedRenderbufferParameteriv(id, GL_RENDERBUFFER_WIDTH, &allocated);
    if (allocated != width) {
        throw Error("Renderbuffer: cannot allocate " + sizeText(width, height) + " " +
                    glEnumName(internalFormat));
    }
}

// ---- Framebuffer -----------------------------------------------------------------------------

void Framebuffer::ensureName() {
    if (id_)
        return;
    GLuint id = 0;
    glCreateFramebuffers(1, &id);
    id_ = UniqueName<DeleteFramebuffer>(id);
}

void Framebuffer::checkColorIndex(int index) const {
    GLint maxAttachments = 0;
    glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &maxAttachments);
    if (index < 0 || index >= maxAttachments || index >= 32) {
        throw Error("Framebuffer: colour attachment " + std::to_string(index) +
                    " out of range (GL_MAX_COLOR_ATTACHMENTS " + std::to_string(maxAttachments) +
                    ")");
    }
}

void Framebuffer::noteSize(int width, int height) {
    // GL renders into the intersection of the attachments.
    if (!hasAttachment_) {
        width_ = width;
        height_ = height;
    } else {
        width_ = std::min(width_, width);
        height_ = std::min(height_, height);
    }
    hasAttachment_ = true;
}

void Framebuffer::updateDrawBuffers() {
    std::vector<GLenum> buffers;
    for (int i = 0; i < 32; ++i) {
        if (colorAttachments_ >> i == 0)
            break;
        buffers.push_back((colorAttachments_ >> i) & 1u
                              ? GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(i)
                              : GL_NONE);
    }
    if (buffers.empty()) {
        // Depth-only: no colour buffer to draw to or read from.
        glNamedFramebufferDrawBuffer(id_.get(), GL_NONE);
        glNamedFramebufferReadBuffer(id_.get(), GL_NONE);
        return;
    }
    glNamedFramebufferDrawBuffers(id_.get(), static_cast<GLsizei>(buffers.size()), buffers.data());
    for (GLenum buffer : buffers) {
        if (buffer != GL_NONE) {
            glNamedFramebufferReadBuffer(id_.get(), buffer);
            break;
        }
    }
}

void Framebuffer::attachColor(const Texture2D& texture, int index) {
    if (!texture.id())
        throw Error("Framebuffer: attachColor() of an empty texture");
    checkColorIndex(index);
    ensureName();
    glNamedFramebufferTexture(id_.get(), GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(index),
                              texture.id(), 0);
    colorAttachments_ |= 1u << index;
    noteSize(texture.width(), texture.height());
    updateDrawBuffers();
}

void Framebuffer::attachColor(const Renderbuffer& renderbuffer, int index) {
    if (!renderbuffer.id())
        throw Error("Framebuffer: attachColor() of an empty renderbuffer");
    checkColorIndex(index);
    ensureName();
    glNamedFramebufferRenderbuffer(id_.get(), GL_COLOR_ATTACHMENT0 + static_cast<GLenum>(index),
                                   GL_RENDERBUFFER, renderbuffer.id());
    colorAttachments_ |= 1u << index;
    noteSize(renderbuffer.width(), renderbuffer.height());
    updateDrawBuffers();
}

void Framebuffer::attachDepth(const Texture2D& texture) {
    if (!texture.id())
        throw Error("Framebuffer: attachDepth() of an empty texture");
    if (!isDepthFormat(texture.internalFormat())) {
        throw Error("Framebuffer: attachDepth() of a " + glEnumName(texture.internalFormat()) +
                    " texture, expected a depth format");
    }
    ensureName();
    const GLenum attachment = isDepthStencilFormat(texture.internalFormat())
                                  ? GL_DEPTH_STENCIL_ATTACHMENT
                                  : GL_DEPTH_ATTACHMENT;
    glNamedFramebufferTexture(id_.get(), attachment, texture.id(), 0);
    noteSize(texture.width(), texture.height());
    updateDrawBuffers();
}

void Framebuffer::attachDepth(const Renderbuffer& renderbuffer) {
    if (!renderbuffer.id())
        throw Error("Framebuffer: attachDepth() of an empty renderbuffer");
    if (!isDepthFormat(renderbuffer.internalFormat())) {
        throw Error("Framebuffer: attachDepth() of a " + glEnumName(renderbuffer.internalFormat()) +
                    " renderbuffer, expected a depth format");
    }
    ensureName();
    const GLenum attachment = isDepthStencilFormat(renderbuffer.internalFormat())
                                  ? GL_DEPTH_STENCIL_ATTACHMENT
                                  : GL_DEPTH_ATTACHMENT;
    glNamedFramebufferRenderbuffer(id_.get(), attachment, GL_RENDERBUFFER, renderbuffer.id());
    noteSize(renderbuffer.width(), renderbuffer.height());
    updateDrawBuffers();
}

void Framebuffer::setDefaultSize(int width, int height) {
    if (width <= 0 || height <= 0)
        throw Error("Framebuffer: invalid default size " + sizeText(width, height));
    ensureName();
    glNamedFramebufferParameteri(id_.get(), GL_FRAMEBUFFER_DEFAULT_WIDTH, width);
    glNamedFramebufferParameteri(id_.get(), GL_FRAMEBUFFER_DEFAULT_HEIGHT, height);
    if (!hasAttachment_) {
        width_ = width;
        height_ = height;
    }
}

void Framebuffer::checkComplete() const {
    if (!id_)
        throw Error("Framebuffer: incomplete (nothing attached and no default size)");
    const GLenum status = glCheckNamedFramebufferStatus(id_.get(), GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE)
        throw Error("Framebuffer: incomplete (" + glEnumName(status) + ")");
}

void Framebuffer::bind() const {
    if (!id_)
        throw Error("Framebuffer: bind() before anything was attached");
    glBindFramebuffer(GL_FRAMEBUFFER, id_.get());
    glViewport(0, 0, width_, height_);
}

void Framebuffer::bindDefault() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

bool Framebuffer::hasColor(int index) const {
    return id_ && index >= 0 && index < 32 && ((colorAttachments_ >> index) & 1u) != 0;
}

void Framebuffer::clearColor(int index, const glm::vec4& value) {
    if (!hasColor(index))
        throw Error("Framebuffer: clearColor() of colour attachment " + std::to_string(index) +
                    ", which is not attached");
    glClearNamedFramebufferfv(id_.get(), GL_COLOR, index, &value[0]);
}

void Framebuffer::clearColor(int index, const glm::uvec4& value) {
    if (!hasColor(index))
        throw Error("Framebuffer: clearColor() of colour attachment " + std::to_string(index) +
                    ", which is not attached");
    glClearNamedFramebufferuiv(id_.get(), GL_COLOR, index, &value[0]);
}

void Framebuffer::clearDepth(float depth) {
    if (!id_)
        throw Error("Framebuffer: clearDepth() before anything was attached");
    glClearNamedFramebufferfv(id_.get(), GL_DEPTH, 0, &depth);
}

// ---- VertexArray -----------------------------------------------------------------------------

GLuint VertexArray::name() const {
    if (!id_) {
        GLuint id = 0;
        glCreateVertexArrays(1, &id);
        id_ = UniqueName<DeleteVertexArray>(id);
    }
    return id_.get();
}

void VertexArray::setVertexBuffer(GLuint binding, const Buffer& buffer, std::size_t offset,
                                  std::size_t stride) {
    if (!buffer.id())
        throw Error("VertexArray: vertex buffer was never allocated");
    glVertexArrayVertexBuffer(name(), binding, buffer.id(), static_cast<GLintptr>(offset),
                              static_cast<GLsizei>(stride));
}

void VertexArray::setAttribute(GLuint index, GLuint binding, int components, GLenum type,
                               std::size_t relativeOffset, bool normalized) {
    const GLuint vao = name();
    glVertexArrayAttribFormat(vao, index, components, type, normalized ? GL_TRUE : GL_FALSE,
                              static_cast<GLuint>(relativeOffset));
    glVertexArrayAttribBinding(vao, index, binding);
    glEnableVertexArrayAttrib(vao, index);
}

void VertexArray::setIntegerAttribute(GLuint index, GLuint binding, int components, GLenum type,
                                      std::size_t relativeOffset) {
    const GLuint vao = name();
    glVertexArrayAttribIFormat(vao, index, components, type, static_cast<GLuint>(relativeOffset));
    glVertexArrayAttribBinding(vao, index, binding);
    glEnableVertexArrayAttrib(vao, index);
}

void VertexArray::setIndexBuffer(const Buffer& buffer) {
    if (!buffer.id())
        throw Error("VertexArray: index buffer was never allocated");
    glVertexArrayElementBuffer(name(), buffer.id());
}

void VertexArray::bind() const {
    glBindVertexArray(name());
}

GLuint VertexArray::id() const {
    return name();
}

}  // namespace strata::gl
