#pragma once

#include <cstdint>
#include <memory>
#include <string>

struct GLFWwindow;

namespace strata::gl {

// How Context::createHeadless() gets a context. Auto tries the EGL device platform (NVIDIA and
// other GPU drivers without a display), then Mesa's surfaceless platform (llvmpipe in CI).
enum class ContextMode { Auto, Device, Surfaceless, Window };

// Reads STRATA_GL (device | surfaceless | window); unset or empty means Auto. Any other value
// throws UsageError naming the value and the allowed ones.
ContextMode contextModeFromEnvironment();
const char* toString(ContextMode mode);

struct ContextInfo {
    std::string platform;  // "EGL device", "EGL surfaceless" or "GLFW window"
    std::string device;    // EGL device: its DRM node, or "software"; empty otherwise
    std::string vendor;
    std::string renderer;
    std::string version;
    std::string glslVersion;
};

// An OpenGL 4.5 core context. Creating one makes it current on the calling thread and checks the
// required capabilities (requireCapabilities()), so code holding a Context can rely on them.
//
// GL objects (Buffer, Texture2D, Program, ...) remember the context they were created in and only
// delete their names while that context is current: names outlive nothing once their context is
// gone, and deleting them in another context would delete someone else's objects.
class Context {
public:
    // Headless context, rendering into framebuffer objects only (no default framebuffer).
    // Throws Error naming every platform tried and why it failed.
    static std::unique_ptr<Context> createHeadless(ContextMode mode = contextModeFromEnvironment());
    // GLFW window with an OpenGL 4.5 core context; visible=false keeps the window hidden.
    static std::unique_ptr<Context> createWindow(int width, int height, const std::string& title,
                                                 bool visible = true);

    // The process-wide context used by processors: the one given to setShared(), else created by
    // createHeadless() on first use. It is made current on the calling thread if it is not.
    static Context& shared();
    // Replaces (and destroys) the shared context; nullptr just destroys it. The viewer hands its
    // window context over so that processors render with it.
    static void setShared(std::unique_ptr<Context> context);
    static bool hasShared();

    // The strata Context current on the calling thread, or nullptr.
    static Context* current();
    // Makes no strata context current on the calling thread (EGL and GLFW alike), so that another
    // OpenGL user of the thread (VTK's GLX context in strata_bench_peer) can make its own current;
    // current() is nullptr afterwards, and the next makeCurrent() or shared() makes one current
    // again. No GL object of a strata context may be created or destroyed meanwhile.
    static void releaseCurrent();

    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context();

    void makeCurrent();
    bool isCurrent() const;
    const ContextInfo& info() const { return info_; }
    GLFWwindow* window() const;  // nullptr for headless contexts
    void swapBuffers();          // window contexts only

    // Unique for the life of the process (never reused, unlike addresses).
    std::uint64_t serial() const { return serial_; }

    struct Impl;

private:
    explicit Context(std::unique_ptr<Impl> impl);
    void finishCreation();

    std::unique_ptr<Impl> impl_;
    ContextInfo info_;
    std::uint64_t serial_ = 0;
};

// Serial of the Context current on the calling thread, 0 when none is.
std::uint64_t currentContextSerial();

}  // namespace strata::gl
