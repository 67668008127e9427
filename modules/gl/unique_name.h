#pragma once

#include <epoxy/gl.h>

#include <cstdint>
#include <utility>

#include "gl/context.h"

namespace strata::gl {

// A GL object name that deletes itself, move-only. It remembers the Context it was created in
// and deletes the name only while that context is current: once the context is destroyed its
// names are gone with it, and the same number in another context names someone else's object.
// Names made while no strata Context was current (a caller-managed context) are always deleted.
template <class Deleter>
class UniqueName {
public:
    UniqueName() = default;
    explicit UniqueName(GLuint id) noexcept : id_(id), context_(currentContextSerial()) {}
    UniqueName(UniqueName&& other) noexcept
        : id_(std::exchange(other.id_, 0)), context_(other.context_) {}
    UniqueName& operator=(UniqueName&& other) noexcept {
        if (this != &other) {
            reset();
            id_ = std::exchange(other.id_, 0);
            context_ = other.context_;
        }
        return *this;
    }
    UniqueName(const UniqueName&) = delete;
    UniqueName& operator=(const UniqueName&) = delete;
    ~UniqueName() { reset(); }

    void reset() noexcept {
        if (id_ != 0 && (context_ == 0 || context_ == currentContextSerial()))
            Deleter{}(id_);
        id_ = 0;
    }
    GLuint get() const noexcept { return id_; }
    explicit operator bool() const noexcept { return id_ != 0; }

private:
    GLuint id_ = 0;
    std::uint64_t context_ = 0;
};

struct DeleteBuffer {
    void operator()(GLuint id) const { glDeleteBuffers(1, &id); }
};
struct DeleteTexture {
    void operator()(GLuint id) const { glDeleteTextures(1, &id); }
};
struct DeleteFramebuffer {
    void operator()(GLuint id) const { glDeleteFramebuffers(1, &id); }
};
struct DeleteRenderbuffer {
    void operator()(GLuint id) const { glDeleteRenderbuffers(1, &id); }
};
struct DeleteVertexArray {
    void operator()(GLuint id) const { glDeleteVertexArrays(1, &id); }
};
struct DeleteQuery {
    void operator()(GLuint id) const { glDeleteQueries(1, &id); }
};
struct DeleteProgram {
    void operator()(GLuint id) const { glDeleteProgram(id); }
};
struct DeleteShader {
    void operator()(GLuint id) const { glDeleteShader(id); }
};

}  // namespace strata::gl
