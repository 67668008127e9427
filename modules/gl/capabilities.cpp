#include "gl/capabilities.h"

#include <epoxy/gl.h>

#include "core/error.h"

namespace strata::gl {

namespace {

int getInt(GLenum name) {
    GLint value = 0;
    glGetIntegerv(name, &value);
    return value;
}

int getIndexedInt(GLenum name, GLuint index) {
    GLint value = 0;
    glGetIntegeri_v(name, index, &value);
    return value;
}

std::string getString(GLenum name) {
    const auto* text = reinterpret_cast<const char*>(glGetString(name));
    return text ? text : "";
}

}  // namespace

std::vector<std::string> Capabilities::missing() const {
    std::vector<std::string> out;
    if (!versionAtLeast(4, 5))
        out.push_back("OpenGL 4.5 (have " + std::to_string(major) + "." + std::to_string(minor) +
                      ")");
    if (!core)
        out.push_back("core profile");
    if (!directStateAccess)
        out.push_back("direct state access (needs 4.5)");
    if (!computeShaders)
        out.push_back("compute shaders (needs 4.3)");
    if (!shaderStorageBuffers)
        out.push_back("shader storage buffers (needs 4.3)");
    if (!imageLoadStore)
        out.push_back("image load/store (needs 4.2)");
    if (!atomicCounters)
        out.push_back("atomic counters (needs 4.2)");
    // The A-buffer capture writes fragments from the fragment shader; compute-only support for
    // storage buffers and images is not enough.
    if (shaderStorageBuffers && maxFragmentShaderStorageBlocks < 1)
        out.push_back("shader storage blocks in fragment shaders (have 0)");
    if (imageLoadStore && maxFragmentImageUniforms < 1)
        out.push_back("image uniforms in fragment shaders (have 0)");
    return out;
}

Capabilities queryCapabilities() {
    Capabilities caps;
    caps.major = getInt(GL_MAJOR_VERSION);
    caps.minor = getInt(GL_MINOR_VERSION);
    caps.core = (getInt(GL_CONTEXT_PROFILE_MASK) & GL_CONTEXT_CORE_PROFILE_BIT) != 0;
    caps.renderer = getString(GL_RENDERER);
    caps.version = getString(GL_VERSION);

    // A feature counts when the version has it in core or the extension is exposed; epoxy knows
    // both and answers for the current context.
    auto has = [&](int major, int minor, const char* extension) {
        return caps.versionAtLeast(major, minor) || epoxy_has_gl_extension(extension);
    };
    caps.directStateAccess = has(4, 5, "GL_ARB_direct_state_access");
    caps.computeShaders = has(4, 3, "GL_ARB_compute_shader");
    caps.shaderStorageBuffers = has(4, 3, "GL_ARB_shader_storage_buffer_object");
    caps.imageLoadStore = has(4, 2, "GL_ARB_shader_image_load_store");
    caps.atomicCounters = has(4, 2, "GL_ARB_shader_atomic_counters");
    caps.timerQueries = has(3, 3, "GL_ARB_timer_query");
    caps.debugOutput = has(4, 3, "GL_KHR_debug");

    if (caps.computeShaders) {
        caps.maxComputeWorkGroupInvocations = getInt(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS);
        caps.maxComputeSharedMemorySize = getInt(GL_MAX_COMPUTE_SHARED_MEMORY_SIZE);
        for (GLuint i = 0; i < 3; ++i) {
            caps.maxComputeWorkGroupSize[i] = getIndexedInt(GL_MAX_COMPUTE_WORK_GROUP_SIZE, i);
            caps.maxComputeWorkGroupCount[i] = getIndexedInt(GL_MAX_COMPUTE_WORK_GROUP_COUNT, i);
        }
    }
    if (caps.shaderStorageBuffers) {
        GLint64 blockSize = 0;
        glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &blockSize);
        caps.maxShaderStorageBlockSize = blockSize;
        caps.maxShaderStorageBufferBindings = getInt(GL_MAX_SHADER_STORAGE_BUFFER_BINDINGS);
        caps.maxFragmentShaderStorageBlocks = getInt(GL_MAX_FRAGMENT_SHADER_STORAGE_BLOCKS);
        caps.maxComputeShaderStorageBlocks = getInt(GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS);
    }
    if (caps.imageLoadStore) {
        caps.maxImageUnits = getInt(GL_MAX_IMAGE_UNITS);
        caps.maxFragmentImageUniforms = getInt(GL_MAX_FRAGMENT_IMAGE_UNIFORMS);
    }
    if (caps.atomicCounters)
        caps.maxFragmentAtomicCounters = getInt(GL_MAX_FRAGMENT_ATOMIC_COUNTERS);
    caps.maxTextureSize = getInt(GL_MAX_TEXTURE_SIZE);
    caps.max3DTextureSize = getInt(GL_MAX_3D_TEXTURE_SIZE);
    caps.maxArrayTextureLayers = getInt(GL_MAX_ARRAY_TEXTURE_LAYERS);
    caps.maxColorAttachments = getInt(GL_MAX_COLOR_ATTACHMENTS);
    caps.maxUniformBufferBindings = getInt(GL_MAX_UNIFORM_BUFFER_BINDINGS);
    return caps;
}

void requireCapabilities() {
    requireCapabilities(queryCapabilities());
}

void requireCapabilities(const Capabilities& capabilities) {
    const std::vector<std::string> missing = capabilities.missing();
    if (missing.empty())
        return;
    throw Error("OpenGL: missing required features: " + joinList(missing) + " (renderer: " +
                (capabilities.renderer.empty() ? "unknown" : capabilities.renderer) +
                ", version: " + (capabilities.version.empty() ? "unknown" : capabilities.version) +
                "). Strata needs OpenGL 4.5 core with compute shaders, shader storage buffers, "
                "image load/store and atomic counters; set STRATA_GL=device|surfaceless|window "
                "to choose another context");
}

}  // namespace strata::gl
