#pragma once

#include <epoxy/gl.h>

#include <glm/glm.hpp>

#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "gl/shader_source.h"
#include "gl/unique_name.h"

namespace strata::gl {

// A linked GL program built from files under the shader search path. Compile and link failures
// throw Error with the driver log mapped back to the files:
//   shader 'mesh/opaque.frag': compile failed:
//   glsl/mesh/opaque.frag(42): error: ...
class Program {
public:
    Program() = default;  // empty; lets processors hold a Program before they build it
    static Program compute(const std::string& path, const std::vector<ShaderDefine>& defines = {});
    static Program graphics(const std::string& vertexPath, const std::string& fragmentPath,
                            const std::vector<ShaderDefine>& defines = {});

    Program(Program&& other) noexcept;
    Program& operator=(Program&& other) noexcept;
    ~Program();

    GLuint id() const { return id_.get(); }
    const std::string& name() const { return name_; }  // "mesh/opaque.vert + mesh/opaque.frag"
    void use() const;

    // -1 for names the program does not have (or the compiler optimised away), which the
    // setters ignore as GL itself does. Locations are cached per name.
    GLint uniformLocation(std::string_view uniform) const;

    void set(const char* uniform, int value) const;
    void set(const char* uniform, unsigned value) const;
    void set(const char* uniform, float value) const;
    void set(const char* uniform, const glm::vec2& value) const;
    void set(const char* uniform, const glm::vec3& value) const;
    void set(const char* uniform, const glm::vec4& value) const;
    void set(const char* uniform, const glm::ivec2& value) const;
    void set(const char* uniform, const glm::ivec3& value) const;
    void set(const char* uniform, const glm::ivec4& value) const;
    void set(const char* uniform, const glm::uvec2& value) const;
    void set(const char* uniform, const glm::uvec3& value) const;
    void set(const char* uniform, const glm::uvec4& value) const;
    void set(const char* uniform, const glm::mat3& value) const;
    void set(const char* uniform, const glm::mat4& value) const;

    // Compute programs: local_size from the shader.
    glm::uvec3 workGroupSize() const;
    // use() + glDispatchCompute; throws Error when the program is not a compute program or the
    // group count exceeds GL_MAX_COMPUTE_WORK_GROUP_COUNT. Memory barriers are the caller's.
    void dispatch(glm::uvec3 groups) const;
    // Enough groups to cover `invocations` (rounded up to whole work groups); the shader
    // must ignore the invocations past the end.
    void dispatchCovering(glm::uvec3 invocations) const;

private:
    struct StringHash {
        using is_transparent = void;
        std::size_t operator()(std::string_view text) const noexcept {
            return std::hash<std::string_view>{}(text);
        }
    };

    Program(UniqueName<DeleteProgram> id, std::string name);

    UniqueName<DeleteProgram> id_;
    std::string name_;
    glm::uvec3 workGroupSize_{0};  // zero for graphics programs
    glm::uvec3 maxWorkGroupCount_{0};
    mutable std::unordered_map<std::string, GLint, StringHash, std::equal_to<>> locations_;
};

// The compiled variants of one program, keyed by their defines: a processor switching options
// back and forth compiles each variant once. Empty paths make an empty cache (get() throws).
class ProgramCache {
public:
    ProgramCache() = default;
    static ProgramCache compute(std::string path);
    static ProgramCache graphics(std::string vertexPath, std::string fragmentPath);

    // The variant with these defines (in this order), compiled on first use.
    const Program& get(const std::vector<ShaderDefine>& defines);
    std::size_t size() const { return programs_.size(); }

private:
    std::string vertexPath_, path_;  // path_: the compute or fragment shader
    std::map<std::string, Program> programs_;
};

}  // namespace strata::gl
