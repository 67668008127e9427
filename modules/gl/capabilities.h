#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace strata::gl {

// What the current context offers. Strata needs OpenGL 4.5 core with compute shaders, shader
// storage buffers, image load/store and atomics, also in fragment shaders (A-buffer capture).
struct Capabilities {
    int major = 0;
    int minor = 0;
    bool core = false;  // core profile (not compatibility)
    bool directStateAccess = false;
    bool computeShaders = false;
    bool shaderStorageBuffers = false;
    bool imageLoadStore = false;
    bool atomicCounters = false;
    bool timerQueries = false;
    bool debugOutput = false;

    int maxComputeWorkGroupInvocations = 0;
    int maxComputeWorkGroupSize[3] = {0, 0, 0};
    int maxComputeWorkGroupCount[3] = {0, 0, 0};
    int maxComputeSharedMemorySize = 0;
    std::int64_t maxShaderStorageBlockSize = 0;  // bytes
    int maxShaderStorageBufferBindings = 0;
    int maxFragmentShaderStorageBlocks = 0;
    int maxComputeShaderStorageBlocks = 0;
    int maxImageUnits = 0;
    int maxFragmentImageUniforms = 0;
    int maxFragmentAtomicCounters = 0;
    int maxTextureSize = 0;
    int max3DTextureSize = 0;
    int maxArrayTextureLayers = 0;
    int maxColorAttachments = 0;
    int maxUniformBufferBindings = 0;

    std::string renderer;
    std::string version;

    bool versionAtLeast(int wantMajor, int wantMinor) const {
        return major > wantMajor || (major == wantMajor && minor >= wantMinor);
    }
    // Names of the missing required features, e.g. "compute shaders (needs 4.3)"; empty if none.
    std::vector<std::string> missing() const;
};

Capabilities queryCapabilities();  // of the current context

// Throws Error "OpenGL: missing required features: ... (renderer: ..., version: ...)" listing
// every missing feature at once, so one run tells the user everything.
void requireCapabilities();
void requireCapabilities(const Capabilities& capabilities);

}  // namespace strata::gl
