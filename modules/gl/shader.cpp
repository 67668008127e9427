#include "gl/shader.h"

#include <glm/gtc/type_ptr.hpp>

#include "core/error.h"
#include "core/logging.h"

namespace strata::gl {

namespace {

std::string trimmedLog(std::string log) {
    while (!log.empty() &&
           (log.back() == '\n' || log.back() == '\r' || log.back() == ' ' || log.back() == '\0'))
        log.pop_back();
    return log;
}

std::string shaderLog(GLuint shader) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    if (length <= 0)
        return "";
    std::string log(static_cast<std::size_t>(length), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    return trimmedLog(std::move(log));
}

std::string programLog(GLuint program) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    if (length <= 0)
        return "";
    std::string log(static_cast<std::size_t>(length), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    return trimmedLog(std::move(log));
}

UniqueName<DeleteShader> compileShader(GLenum stage, const std::string& path,
                                       const std::vector<ShaderDefine>& defines) {
    const ShaderSource source = preprocessShader(path, defines);
    UniqueName<DeleteShader> shader(glCreateShader(stage));
    if (!shader)
        throw Error("shader '" + path + "': glCreateShader failed (no current context?)");
    const char* text = source.text.c_str();
    const auto length = static_cast<GLint>(source.text.size());
    glShaderSource(shader.get(), 1, &text, &length);
    glCompileShader(shader.get());
    GLint ok = GL_FALSE;
    glGetShaderiv(shader.get(), GL_COMPILE_STATUS, &ok);
    const std::string log = source.mapLog(shaderLog(shader.get()));
    if (ok != GL_TRUE)
        throw Error("shader '" + path + "': compile failed:\n" + log);
    if (!log.empty())
        Log::warn("gl", "shader '" + path + "': compiler messages:\n" + log);
    return shader;
}

UniqueName<DeleteProgram> link(const std::string& name,
                               const std::vector<const UniqueName<DeleteShader>*>& shaders) {
    UniqueName<DeleteProgram> program(glCreateProgram());
    if (!program)
        throw Error("program '" + name + "': glCreateProgram failed");
    for (const auto* shader : shaders)
        glAttachShader(program.get(), shader->get());
    glLinkProgram(program.get());
    // Detached shaders are deleted with their UniqueName; the program keeps its binary.
    for (const auto* shader : shaders)
        glDetachShader(program.get(), shader->get());
    GLint ok = GL_FALSE;
    glGetProgramiv(program.get(), GL_LINK_STATUS, &ok);
    const std::string log = programLog(program.get());
    if (ok != GL_TRUE)
        throw Error("program '" + name + "': link failed:\n" + log);
    if (!log.empty())
        Log::warn("gl", "program '" + name + "': linker messages:\n" + log);
    return program;
}

std::string toString(glm::uvec3 v) {
    return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) +
           ")";
}

}  // namespace

Program::Program(UniqueName<DeleteProgram> id, std::string name)
    : id_(std::move(id)), name_(std::move(name)) {}

Program::Program(Program&& other) noexcept = default;
Program& Program::operator=(Program&& other) noexcept = default;
Program::~Program() = default;

Program Program::compute(const std::string& path, const std::vector<ShaderDefine>& defines) {
    const auto shader = compileShader(GL_COMPUTE_SHADER, path, defines);
    Program program(link(path, {&shader}), path);
    GLint size[3] = {0, 0, 0};
    glGetProgramiv(program.id(), GL_COMPUTE_WORK_GROUP_SIZE, size);
    program.workGroupSize_ = glm::uvec3(size[0], size[1], size[2]);
    for (GLuint i = 0; i < 3; ++i) {
        GLint count = 0;
        glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, i, &count);
        program.maxWorkGroupCount_[static_cast<int>(i)] = static_cast<unsigned>(count);
    }
    return program;
}

Program Program::graphics(const std::string& vertexPath, const std::string& fragmentPath,
                          const std::vector<ShaderDefine>& defines) {
    const auto vertex = compileShader(GL_VERTEX_SHADER, vertexPath, defines);
    const auto fragment = compileShader(GL_FRAGMENT_SHADER, fragmentPath, defines);
    std::string name = vertexPath + " + " + fragmentPath;
    auto id = link(name, {&vertex, &fragment});
    return Program(std::move(id), std::move(name));
}

void Program::use() const {
    if (!id_)
        throw Error("Program: use() of an empty program");
    glUseProgram(id_.get());
}

GLint Program::uniformLocation(std::string_view uniform) const {
    if (!id_)
        return -1;
    if (auto it = locations_.find(uniform); it != locations_.end())
        return it->second;
    const std::string key(uniform);
    const GLint location = glGetUniformLocation(id_.get(), key.c_str());
    locations_.emplace(key, location);
    return location;
}

// glProgramUniform* (GL 4.1) sets values without binding the program, so setting uniforms
// never disturbs whatever program is in use.
void Program::set(const char* uniform, int value) const {
    glProgramUniform1i(id(), uniformLocation(uniform), value);
}
void Program::set(const char* uniform, unsigned value) const {
    glProgramUniform1ui(id(), uniformLocation(uniform), value);
}
void Program::set(const char* uniform, float value) const {
    glProgramUniform1f(id(), uniformLocation(uniform), value);
}
void Program::set(const char* uniform, const glm::vec2& value) const {
    glProgramUniform2fv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::vec3& value) const {
    glProgramUniform3fv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::vec4& value) const {
    glProgramUniform4fv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::ivec2& value) const {
    glProgramUniform2iv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::ivec3& value) const {
    glProgramUniform3iv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::ivec4& value) const {
    glProgramUniform4iv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::uvec2& value) const {
    glProgramUniform2uiv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::uvec3& value) const {
    glProgramUniform3uiv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::uvec4& value) const {
    glProgramUniform4uiv(id(), uniformLocation(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::mat3& value) const {
    glProgramUniformMatrix3fv(id(), uniformLocation(uniform), 1, GL_FALSE, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::mat4& value) const {
    glProgramUniformMatrix4fv(id(), uniformLocation(uniform), 1, GL_FALSE, glm::value_ptr(value));
}

glm::uvec3 Program::workGroupSize() const {
    return workGroupSize_;
}

void Program::dispatch(glm::uvec3 groups) const {
    if (!id_)
        throw Error("Program: dispatch() of an empty program");
    if (workGroupSize_.x == 0)
        throw Error("program '" + name_ + "': dispatch() needs a compute program");
    if (groups.x > maxWorkGroupCount_.x || groups.y > maxWorkGroupCount_.y ||
        groups.z > maxWorkGroupCount_.z) {
        throw Error("program '" + name_ + "': dispatch of " + toString(groups) +
                    " work groups exceeds GL_MAX_COMPUTE_WORK_GROUP_COUNT " +
                    toString(maxWorkGroupCount_));
    }
    glUseProgram(id_.get());
    glDispatchCompute(groups.x, groups.y, groups.z);
}

void Program::dispatchCovering(glm::uvec3 invocations) const {
    if (workGroupSize_.x == 0)
        throw Error("program '" + name_ + "': dispatchCovering() needs a compute program");
    dispatch((invocations + workGroupSize_ - 1u) / workGroupSize_);
}

ProgramCache ProgramCache::compute(std::string path) {
    ProgramCache cache;
    cache.path_ = std::move(path);
    return cache;
}

ProgramCache ProgramCache::graphics(std::string vertexPath, std::string fragmentPath) {
    ProgramCache cache;
    cache.vertexPath_ = std::move(vertexPath);
    cache.path_ = std::move(fragmentPath);
    return cache;
}

const Program& ProgramCache::get(const std::vector<ShaderDefine>& defines) {
    if (path_.empty())
        throw Error("ProgramCache: no shader given");
    std::string key;
    for (const auto& d : defines)
        key += d.name + "=" + d.value + ";";
    auto it = programs_.find(key);
    if (it == programs_.end()) {
        Program program = vertexPath_.empty() ? Program::compute(path_, defines)
                                              : Program::graphics(vertexPath_, path_, defines);
        it = programs_.emplace(std::move(key), std::move(program)).first;
    }
    return it->second;
}

}  // namespace strata::gl
