#include "gl/context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

// epoxy provides the GL declarations; GLFW must not pull in its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/logging.h"
#include "gl/capabilities.h"

namespace strata::gl {

namespace {

constexpr const char* kModeHint = "set STRATA_GL=device|surfaceless|window to choose the platform";

bool envFlag(const char* name) {
    const char* value = std::getenv(name);
    return value && *value && std::strcmp(value, "0") != 0;
}

// STRATA_GL_DEBUG=1 asks for a debug context whose messages go to the log; off by default
// because drivers run slower with debug output enabled.
bool debugRequested() {
    return envFlag("STRATA_GL_DEBUG");
}

bool hasToken(const char* list, const char* name) {
    if (!list)
        return false;
    const std::size_t length = std::strlen(name);
    for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += length) {
        const bool startOk = p == list || p[-1] == ' ';
        const bool endOk = p[length] == ' ' || p[length] == '\0';
        if (startOk && endOk)
            return true;
    }
    return false;
}

std::string eglErrorName(EGLint code) {
    switch (code) {
        case EGL_SUCCESS:
            return "EGL_SUCCESS";
        case EGL_NOT_INITIALIZED:
            return "EGL_NOT_INITIALIZED";
        case EGL_BAD_ACCESS:
            return "EGL_BAD_ACCESS";
        case EGL_BAD_ALLOC:
            return "EGL_BAD_ALLOC";
        case EGL_BAD_ATTRIBUTE:
            return "EGL_BAD_ATTRIBUTE";
        case EGL_BAD_CONFIG:
            return "EGL_BAD_CONFIG";
        case EGL_BAD_CONTEXT:
            return "EGL_BAD_CONTEXT";
        case EGL_BAD_CURRENT_SURFACE:
            return "EGL_BAD_CURRENT_SURFACE";
        case EGL_BAD_DISPLAY:
            return "EGL_BAD_DISPLAY";
        case EGL_BAD_MATCH:
            return "EGL_BAD_MATCH";
        case EGL_BAD_NATIVE_PIXMAP:
            return "EGL_BAD_NATIVE_PIXMAP";
        case EGL_BAD_NATIVE_WINDOW:
            return "EGL_BAD_NATIVE_WINDOW";
        case EGL_BAD_PARAMETER:
            return "EGL_BAD_PARAMETER";
        case EGL_BAD_SURFACE:
            return "EGL_BAD_SURFACE";
        case EGL_CONTEXT_LOST:
            return "EGL_CONTEXT_LOST";
        default: {
            std::ostringstream out;
            out << "EGL error 0x" << std::hex << code;
            return out.str();
        }
    }
}

std::string eglFailure(const char* what) {
    return std::string(what) + " failed (" + eglErrorName(eglGetError()) + ")";
}

// eglTerminate() ends every context on a display, and eglGetPlatformDisplay returns the same
// handle for the same device, so two Contexts on one device share the display: count users.
std::mutex gDisplayMutex;
std::map<EGLDisplay, int> gDisplayUsers;

bool acquireDisplay(EGLDisplay display, std::string& failure) {
    std::lock_guard lock(gDisplayMutex);
    int& users = gDisplayUsers[display];
    if (users == 0) {
        EGLint major = 0, minor = 0;
        if (!eglInitialize(display, &major, &minor)) {
            failure = eglFailure("eglInitialize");
            gDisplayUsers.erase(display);
            return false;
        }
    }
    ++users;
    return true;
}

void releaseDisplay(EGLDisplay display) {
    std::lock_guard lock(gDisplayMutex);
    auto it = gDisplayUsers.find(display);
    if (it == gDisplayUsers.end())
        return;
    if (--it->second == 0) {
        eglTerminate(display);
        gDisplayUsers.erase(it);
    }
}

// GLFW reports errors through a callback; keep the last one for the exception text.
std::string gGlfwLastError;
int gGlfwWindows = 0;  // glfwTerminate() once the last window is gone
std::mutex gGlfwMutex;

void glfwErrorCallback(int code, const char* description) {
    gGlfwLastError = description ? description : "GLFW error " + std::to_string(code);
}

thread_local Context* tCurrent = nullptr;

// Recursive: a failed creation inside shared() destroys a Context, whose destructor looks at
// the shared context too.
std::recursive_mutex gSharedMutex;
// Intentionally never destroyed at exit: tearing down EGL from a static destructor races the
// driver's own atexit clean-up. setShared(nullptr) destroys it in an orderly way.
Context* gShared = nullptr;

void GLAPIENTRY debugCallback(GLenum source, GLenum type, GLuint id, GLenum severity,
                              GLsizei /*length*/, const GLchar* message, const void* /*user*/) {
    // Compiler messages arrive as exceptions with file names and lines; these copies have
    // neither.
    if (source == GL_DEBUG_SOURCE_SHADER_COMPILER)
        return;
    std::string text = "GL debug [" + std::to_string(id) + "]: " + (message ? message : "");
    if (type == GL_DEBUG_TYPE_ERROR)
        Log::error("gl", text);
    else if (severity == GL_DEBUG_SEVERITY_HIGH || severity == GL_DEBUG_SEVERITY_MEDIUM)
        Log::warn("gl", text);
    else
        Log::debug("gl", text);
}

std::string glString(GLenum name) {
    const auto* text = reinterpret_cast<const char*>(glGetString(name));
    return text ? text : "";
}

std::uint64_t nextSerial() {
    static std::mutex mutex;
    static std::uint64_t serial = 0;
    std::lock_guard lock(mutex);
    return ++serial;
}

}  // namespace

ContextMode contextModeFromEnvironment() {
    const char* value = std::getenv("STRATA_GL");
    if (!value || !*value)
        return ContextMode::Auto;
    const std::string mode = value;
    if (mode == "device")
        return ContextMode::Device;
    if (mode == "surfaceless")
        return ContextMode::Surfaceless;
    if (mode == "window")
        return ContextMode::Window;
    throw UsageError("STRATA_GL: unknown value '" + mode +
                     "' (allowed: device, surfaceless, window; unset for automatic)");
}

const char* toString(ContextMode mode) {
    switch (mode) {
        case ContextMode::Auto:
            return "auto";
        case ContextMode::Device:
            return "device";
        case ContextMode::Surfaceless:
            return "surfaceless";
        case ContextMode::Window:
            return "window";
    }
    return "?";
}

struct Context::Impl {
    // EGL
    EGLDisplay display = EGL_NO_DISPLAY;
    EGLContext context = EGL_NO_CONTEXT;
    EGLSurface surface = EGL_NO_SURFACE;  // a 1x1 pbuffer only where surfaceless is unsupported
    // GLFW
    GLFWwindow* window = nullptr;

    std::string platform;
    std::string device;

    Impl() = default;
    Impl(const Impl&) = delete;
    Impl& operator=(const Impl&) = delete;

    ~Impl() {
        if (window) {
            std::lock_guard lock(gGlfwMutex);
            if (glfwGetCurrentContext() == window)
                glfwMakeContextCurrent(nullptr);
            glfwDestroyWindow(window);
            if (--gGlfwWindows == 0)
                glfwTerminate();
        }
        if (display != EGL_NO_DISPLAY) {
            if (context != EGL_NO_CONTEXT && eglGetCurrentContext() == context)
                eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            if (surface != EGL_NO_SURFACE)
                eglDestroySurface(display, surface);
            if (context != EGL_NO_CONTEXT)
                eglDestroyContext(display, context);
            releaseDisplay(display);
        }
    }

    // With libglvnd a thread has one current API at a time: making an EGL context current
    // while a GLX (GLFW) one is fails with EGL_BAD_ACCESS, and the reverse fails too. So release
    // the other API's context first.
    bool makeCurrent() const {
        if (window) {
            if (eglGetCurrentContext() != EGL_NO_CONTEXT) {
                eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE,
                               EGL_NO_CONTEXT);
            }
            glfwMakeContextCurrent(window);
            return true;
        }
        {
            std::lock_guard lock(gGlfwMutex);
            if (gGlfwWindows > 0 && glfwGetCurrentContext())
                glfwMakeContextCurrent(nullptr);
        }
        return eglMakeCurrent(display, surface, surface, context) == EGL_TRUE;
    }
};

namespace {

// Creates a 4.5 core context on an EGL display and makes it current. On failure returns nullptr
// and says why in `failure`; whatever was created is released again by ~Impl.
std::unique_ptr<Context::Impl> createOnDisplay(EGLDisplay display, const std::string& platform,
                                               const std::string& device, std::string& failure) {
    if (display == EGL_NO_DISPLAY) {
        failure = eglFailure("eglGetPlatformDisplayEXT");
        return nullptr;
    }
    if (!acquireDisplay(display, failure))
        return nullptr;
    auto impl = std::make_unique<Context::Impl>();
    impl->display = display;
    impl->platform = platform;
    impl->device = device;

    const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
    const char* versionText = eglQueryString(display, EGL_VERSION);
    const bool egl15 =
        versionText && std::strncmp(versionText, "1.", 2) == 0 && std::atoi(versionText + 2) >= 5;
    if (!egl15 && !hasToken(extensions, "EGL_KHR_create_context")) {
        failure = "no way to ask for a core context (EGL " +
                  std::string(versionText ? versionText : "?") + " without EGL_KHR_create_context)";
        return nullptr;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        failure = "desktop OpenGL not offered (" + eglFailure("eglBindAPI") + ")";
        return nullptr;
    }
    const bool surfaceless = hasToken(extensions, "EGL_KHR_surfaceless_context");

    // The default EGL_SURFACE_TYPE is EGL_WINDOW_BIT, which headless displays never offer.
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE,
                                    surfaceless ? EGL_DONT_CARE : EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configCount = 0;
    if (!eglChooseConfig(display, configAttribs, &config, 1, &configCount) || configCount < 1) {
        if (surfaceless && hasToken(extensions, "EGL_KHR_no_config_context")) {
            config = EGL_NO_CONFIG_KHR;
        } else {
            failure = "no OpenGL-renderable EGL config";
            return nullptr;
        }
    }

    std::vector<EGLint> contextAttribs = {
        EGL_CONTEXT_MAJOR_VERSION,       4,
        EGL_CONTEXT_MINOR_VERSION,       5,
        EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT};
    if (debugRequested()) {
        // EGL_CONTEXT_FLAGS_KHR with the debug bit means the same as EGL 1.5's
        // EGL_CONTEXT_OPENGL_DEBUG and works on EGL 1.4 too.
        contextAttribs.insert(contextAttribs.end(),
                              {EGL_CONTEXT_FLAGS_KHR, EGL_CONTEXT_OPENGL_DEBUG_BIT_KHR});
    }
    contextAttribs.push_back(EGL_NONE);
    impl->context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs.data());
    if (impl->context == EGL_NO_CONTEXT) {
        failure = eglFailure("eglCreateContext(OpenGL 4.5 core)");
        return nullptr;
    }
    if (!surfaceless) {
        const EGLint pbufferAttribs[] = {EGL_WIDTH, 1, EGL_HEIGHT, 1, EGL_NONE};
        impl->surface = eglCreatePbufferSurface(display, config, pbufferAttribs);
        if (impl->surface == EGL_NO_SURFACE) {
            failure = "no EGL_KHR_surfaceless_context and " + eglFailure("eglCreatePbufferSurface");
            return nullptr;
        }
    }
    if (!impl->makeCurrent()) {
        failure = eglFailure("eglMakeCurrent");
        return nullptr;
    }
    return impl;
}

std::string deviceName(EGLDeviceEXT device) {
    const char* extensions = eglQueryDeviceStringEXT(device, EGL_EXTENSIONS);
    if (hasToken(extensions, "EGL_EXT_device_drm")) {
        if (const char* file = eglQueryDeviceStringEXT(device, EGL_DRM_DEVICE_FILE_EXT))
            return file;
    }
    if (hasToken(extensions, "EGL_MESA_device_software"))
        return "software";
    return "";
}

}  // namespace

Context::Context(std::unique_ptr<Impl> impl) : impl_(std::move(impl)), serial_(nextSerial()) {}

Context::~Context() {
    const bool wasCurrent = tCurrent == this;
    if (wasCurrent)
        tCurrent = nullptr;
    impl_.reset();
    if (!wasCurrent)
        return;
    // Leave the thread with the shared context current again, so that the objects processors
    // hold keep working (and can delete their names) after a short-lived context goes away.
    std::lock_guard lock(gSharedMutex);
    if (gShared && gShared != this) {
        if (gShared->impl_->makeCurrent())
            tCurrent = gShared;
    }
}

void Context::finishCreation() {
    tCurrent = this;
    info_.platform = impl_->platform;
    info_.device = impl_->device;
    info_.vendor = glString(GL_VENDOR);
    info_.renderer = glString(GL_RENDERER);
    info_.version = glString(GL_VERSION);
    info_.glslVersion = glString(GL_SHADING_LANGUAGE_VERSION);
    requireCapabilities();

    // Whole project convention: pixel rows are tightly packed (the GL default pads rows to
    // 4 bytes, which silently corrupts R8 and RGB8 transfers of odd widths).
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);

    if (debugRequested()) {
        glEnable(GL_DEBUG_OUTPUT);
        glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
        glDebugMessageCallback(debugCallback, nullptr);
    }
    Log::info("gl", "OpenGL " + info_.version + " on " + info_.renderer + " (" + info_.vendor +
                        ") via " + info_.platform +
                        (info_.device.empty() ? "" : " " + info_.device));
}

std::unique_ptr<Context> Context::createHeadless(ContextMode mode) {
    if (mode == ContextMode::Window)
        return createWindow(64, 64, "strata", false);

    std::vector<std::string> tried;
    auto attempt = [&](std::unique_ptr<Impl> impl, const std::string& what,
                       const std::string& failure) -> std::unique_ptr<Context> {
        if (!impl) {
            tried.push_back(what + ": " + failure);
            return nullptr;
        }
        std::unique_ptr<Context> context(new Context(std::move(impl)));
        try {
            context->finishCreation();
        } catch (const Error& error) {
            tried.push_back(what + ": " + error.what());
            return nullptr;
        }
        return context;
    };

    const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!clientExtensions) {
        throw Error(std::string("OpenGL: cannot create a headless context: EGL has no client "
                                "extensions (EGL 1.5 or EGL_EXT_client_extensions needed); ") +
                    kModeHint);
    }
    const bool platformBase = hasToken(clientExtensions, "EGL_EXT_platform_base");

    if (mode == ContextMode::Auto || mode == ContextMode::Device) {
        if (!platformBase || !hasToken(clientExtensions, "EGL_EXT_platform_device") ||
            !hasToken(clientExtensions, "EGL_EXT_device_enumeration")) {
            tried.push_back("EGL device: not supported (no EGL_EXT_platform_device)");
        } else {
            EGLint count = 0;
            eglQueryDevicesEXT(0, nullptr, &count);
            std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(count > 0 ? count : 0));
            if (count > 0)
                eglQueryDevicesEXT(count, devices.data(), &count);
            if (count <= 0)
                tried.push_back("EGL device: no devices");
            devices.resize(static_cast<std::size_t>(count > 0 ? count : 0));
            // libglvnd lists the devices of every installed driver; Mesa's software device can
            // come before the GPU, and a GPU machine should not end up on llvmpipe.
            std::stable_partition(devices.begin(), devices.end(), [](EGLDeviceEXT device) {
                return deviceName(device) != "software";
            });
            for (EGLint i = 0; i < count; ++i) {
                const std::string name = deviceName(devices[static_cast<std::size_t>(i)]);
                const std::string what =
                    "EGL device " + std::to_string(i) + (name.empty() ? "" : " (" + name + ")");
                std::string failure;
                EGLDisplay display = eglGetPlatformDisplayEXT(
                    EGL_PLATFORM_DEVICE_EXT, devices[static_cast<std::size_t>(i)], nullptr);
                auto impl = createOnDisplay(display, "EGL device", name, failure);
                if (auto context = attempt(std::move(impl), what, failure))
                    return context;
            }
        }
    }
    if (mode == ContextMode::Auto || mode == ContextMode::Surfaceless) {
        if (!platformBase || !hasToken(clientExtensions, "EGL_MESA_platform_surfaceless")) {
            tried.push_back("EGL surfaceless: not supported (no EGL_MESA_platform_surfaceless)");
        } else {
            std::string failure;
            EGLDisplay display = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA,
                                                          EGL_DEFAULT_DISPLAY, nullptr);
            auto impl = createOnDisplay(display, "EGL surfaceless", "", failure);
            if (auto context = attempt(std::move(impl), "EGL surfaceless", failure))
                return context;
        }
    }
    throw Error(std::string("OpenGL: cannot create a headless context (mode ") + toString(mode) +
                "; tried " + joinList(tried, "; ") + "); " + kModeHint);
}

std::unique_ptr<Context> Context::createWindow(int width, int height, const std::string& title,
                                               bool visible) {
    if (width <= 0 || height <= 0) {
        throw Error("GLFW window: invalid size " + std::to_string(width) + "x" +
                    std::to_string(height));
    }
    auto impl = std::make_unique<Impl>();
    {
        std::lock_guard lock(gGlfwMutex);
        glfwSetErrorCallback(glfwErrorCallback);
        if (gGlfwWindows == 0) {
            gGlfwLastError.clear();
            if (!glfwInit()) {
                throw Error("GLFW window: cannot initialise GLFW (" + gGlfwLastError + "); " +
                            kModeHint);
            }
        }
        glfwDefaultWindowHints();
        glfwWindowHint(GLFW_CLIENT_API, GLFW_OPENGL_API);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
        glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
        glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
        glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
        glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debugRequested() ? GLFW_TRUE : GLFW_FALSE);
        glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
        gGlfwLastError.clear();
        // glfwCreateWindow makes the new context current for a moment, which libglvnd refuses
        // (an X error that ends the process) while an EGL context is current on this thread.
        Context* previous = tCurrent;
        if (eglGetCurrentContext() != EGL_NO_CONTEXT) {
            eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
            tCurrent = nullptr;
        }
        impl->window = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
        if (!impl->window) {
            const std::string reason = gGlfwLastError;
            if (gGlfwWindows == 0)
                glfwTerminate();
            if (previous && !tCurrent && previous->impl_->makeCurrent())
                tCurrent = previous;
            throw Error("GLFW window: cannot create a " + std::to_string(width) + "x" +
                        std::to_string(height) + " window with an OpenGL 4.5 core context (" +
                        reason + "); " + kModeHint);
        }
        ++gGlfwWindows;
    }
    impl->makeCurrent();
    impl->platform = "GLFW window";
    std::unique_ptr<Context> context(new Context(std::move(impl)));
    context->finishCreation();
    return context;
}

Context& Context::shared() {
    std::lock_guard lock(gSharedMutex);
    if (!gShared)
        gShared = createHeadless().release();
    if (tCurrent != gShared) {
        if (!gShared->impl_->makeCurrent()) {
            throw Error("OpenGL: cannot make the shared context current on this thread (" +
                        eglErrorName(eglGetError()) +
                        "); a context is current on one thread at a time");
        }
        tCurrent = gShared;
    }
    return *gShared;
}

void Context::setShared(std::unique_ptr<Context> context) {
    Context* previous = nullptr;
    {
        std::lock_guard lock(gSharedMutex);
        previous = gShared;
        gShared = context.release();
    }
    delete previous;  // outside the lock: ~Context takes it to restore the shared context
}

bool Context::hasShared() {
    std::lock_guard lock(gSharedMutex);
    return gShared != nullptr;
}

Context* Context::current() {
    return tCurrent;
}

void Context::releaseCurrent() {
    if (tCurrent && tCurrent->impl_->window) {
        glfwMakeContextCurrent(nullptr);
    } else if (eglGetCurrentContext() != EGL_NO_CONTEXT) {
        eglMakeCurrent(eglGetCurrentDisplay(), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    tCurrent = nullptr;
}

std::uint64_t currentContextSerial() {
    return tCurrent ? tCurrent->serial() : 0;
}

void Context::makeCurrent() {
    if (!impl_->makeCurrent()) {
        throw Error("OpenGL: cannot make the " + info_.platform + " context current (" +
                    eglErrorName(eglGetError()) +
                    "); a context is current on one thread at a time");
    }
    tCurrent = this;
}

bool Context::isCurrent() const {
    return tCurrent == this;
}

GLFWwindow* Context::window() const {
    return impl_->window;
}

void Context::swapBuffers() {
    if (!impl_->window)
        throw Error("OpenGL: swapBuffers() needs a window context, this one is " + info_.platform);
    glfwSwapBuffers(impl_->window);
}

}  // namespace strata::gl
