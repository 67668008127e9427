#include <gtest/gtest.h>

#include <epoxy/egl.h>

#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "gl/capabilities.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/timer_query.h"

namespace strata::gl {
namespace {

// Sets an environment variable for one scope and restores it afterwards.
class ScopedEnv {
public:
    ScopedEnv(const char* name, const char* value) : name_(name) {
        if (const char* old = std::getenv(name))
            previous_ = old;
        if (value)
            setenv(name, value, 1);
        else
            unsetenv(name);
    }
    ~ScopedEnv() {
        if (previous_)
            setenv(name_, previous_->c_str(), 1);
        else
            unsetenv(name_);
    }
    ScopedEnv(const ScopedEnv&) = delete;
    ScopedEnv& operator=(const ScopedEnv&) = delete;

private:
    const char* name_;
    std::optional<std::string> previous_;
};

class GlContextTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { ShaderSearchPath::addDirectory(STRATA_TEST_GLSL_DIR); }
    void SetUp() override { Context::shared(); }
};

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

TEST_F(GlContextTest, HeadlessContextIsOpenGl45Core) {
    const Context& context = Context::shared();
    const ContextInfo& info = context.info();
    EXPECT_TRUE(info.platform == "EGL device" || info.platform == "EGL surfaceless" ||
                info.platform == "GLFW window")
        << info.platform;
    EXPECT_FALSE(info.vendor.empty());
    EXPECT_FALSE(info.renderer.empty());
    EXPECT_FALSE(info.version.empty());
    EXPECT_FALSE(info.glslVersion.empty());
    // STRATA_GL=window makes the "headless" context a hidden window.
    EXPECT_EQ(context.window() != nullptr, info.platform == "GLFW window");

    const Capabilities caps = queryCapabilities();
    EXPECT_TRUE(caps.versionAtLeast(4, 5)) << caps.major << "." << caps.minor;
    EXPECT_TRUE(caps.core);
    EXPECT_TRUE(caps.missing().empty()) << joinList(caps.missing());
    EXPECT_GE(caps.maxComputeWorkGroupInvocations, 1024);  // the GL 4.3 minimum
    EXPECT_GE(caps.maxShaderStorageBlockSize, std::int64_t{1} << 27);
    EXPECT_GE(caps.max3DTextureSize, 2048);
    EXPECT_GE(caps.maxTextureSize, 16384);
    EXPECT_TRUE(caps.timerQueries);
    std::cout << "[ context  ] " << info.platform << (info.device.empty() ? "" : " " + info.device)
              << ": " << info.renderer << ", " << info.version << "\n";
}

TEST_F(GlContextTest, SurfacelessModeAndSharedContextComesBack) {
    Context& shared = Context::shared();
    {
        auto context = Context::createHeadless(ContextMode::Surfaceless);
        EXPECT_EQ(context->info().platform, "EGL surfaceless");
        EXPECT_FALSE(context->info().renderer.empty());
        EXPECT_TRUE(context->isCurrent());
        EXPECT_EQ(Context::current(), context.get());
        EXPECT_NE(context->serial(), shared.serial());
    }
    // A short-lived context leaves the shared one current, not nothing.
    EXPECT_EQ(Context::current(), &shared);
}

// releaseCurrent() leaves the thread without any current context (what another OpenGL user of
// the thread, VTK in the peer benchmark, needs), and makeCurrent() brings the shared one back.
TEST_F(GlContextTest, ReleaseCurrentLeavesNoContextCurrent) {
    Context& shared = Context::shared();
    ASSERT_EQ(Context::current(), &shared);
    Context::releaseCurrent();
    EXPECT_EQ(Context::current(), nullptr);
    EXPECT_FALSE(shared.isCurrent());
    EXPECT_EQ(eglGetCurrentContext(), EGL_NO_CONTEXT);
    Context::releaseCurrent();  // nothing current: still fine
    shared.makeCurrent();
    EXPECT_EQ(Context::current(), &shared);
    EXPECT_NE(eglGetCurrentContext(), EGL_NO_CONTEXT);
    Buffer buffer(16);  // and it works again
    buffer.clear(7);
    EXPECT_EQ(buffer.download<std::uint32_t>()[0], 7u);
}

TEST_F(GlContextTest, DeviceModeCreatesOrExplains) {
    try {
        auto context = Context::createHeadless(ContextMode::Device);
        EXPECT_EQ(context->info().platform, "EGL device");
    } catch (const Error& error) {
        // Without EGL devices (some containers), the message must say what was tried.
        EXPECT_TRUE(contains(error.what(), "EGL device")) << error.what();
        EXPECT_TRUE(contains(error.what(), "STRATA_GL=device|surfaceless|window")) << error.what();
    }
}

TEST(GlContextMode, FromEnvironment) {
    struct Row {
        const char* value;
        ContextMode expected;
    };
    const Row rows[] = {{nullptr, ContextMode::Auto},
                        {"", ContextMode::Auto},
                        {"device", ContextMode::Device},
                        {"surfaceless", ContextMode::Surfaceless},
                        {"window", ContextMode::Window}};
    for (const Row& row : rows) {
        ScopedEnv env("STRATA_GL", row.value);
        EXPECT_EQ(contextModeFromEnvironment(), row.expected) << (row.value ? row.value : "unset");
    }
}

TEST(GlContextMode, UnknownValueIsAUsageError) {
    ScopedEnv env("STRATA_GL", "bogus");
    try {
        contextModeFromEnvironment();
        FAIL() << "expected UsageError";
    } catch (const UsageError& error) {
        EXPECT_TRUE(contains(error.what(), "'bogus'")) << error.what();
        EXPECT_TRUE(contains(error.what(), "device, surfaceless, window")) << error.what();
    }
    EXPECT_THROW(Context::createHeadless(), UsageError);
}

TEST(GlCapabilities, MissingFeaturesAreListedTogether) {
    Capabilities caps;
    caps.major = 3;
    caps.minor = 3;
    caps.core = true;
    caps.timerQueries = true;
    caps.renderer = "FakeGL 1.0";
    caps.version = "3.3 FakeGL";
    const std::vector<std::string> missing = caps.missing();
    EXPECT_EQ(missing.size(), 6u) << joinList(missing);
    try {
        requireCapabilities(caps);
        FAIL() << "expected Error";
    } catch (const Error& error) {
        const std::string message = error.what();
        EXPECT_EQ(message.rfind("OpenGL: missing required features: ", 0), 0u) << message;
        for (const char* part :
             {"OpenGL 4.5 (have 3.3)", "compute shaders (needs 4.3)",
              "shader storage buffers (needs 4.3)", "image load/store (needs 4.2)",
              "atomic counters (needs 4.2)", "direct state access (needs 4.5)",
              "renderer: FakeGL 1.0", "STRATA_GL=device|surfaceless|window"})
            EXPECT_TRUE(contains(message, part)) << part << " not in: " << message;
    }
}

TEST(GlWindow, CreatesHiddenWindowOrExplains) {
    const bool haveDisplay = std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY");
    if (!haveDisplay) {
        // CI has no display: the error must name GLFW and the way out.
        try {
            Context::createWindow(64, 64, "strata test", false);
            FAIL() << "expected Error without a display";
        } catch (const Error& error) {
            EXPECT_TRUE(contains(error.what(), "GLFW window")) << error.what();
            EXPECT_TRUE(contains(error.what(), "STRATA_GL=")) << error.what();
        }
        return;
    }
    auto context = Context::createWindow(64, 64, "strata test", false);
    EXPECT_EQ(context->info().platform, "GLFW window");
    EXPECT_NE(context->window(), nullptr);
    EXPECT_TRUE(queryCapabilities().missing().empty());
    context->swapBuffers();
}

TEST_F(GlContextTest, ComputeWritesGlobalInvocationId) {
    const Program program = Program::compute("test/global_id.comp");
    EXPECT_EQ(program.workGroupSize(), glm::uvec3(4, 2, 2));
    const glm::uvec3 groups(5, 3, 2);
    const glm::uvec3 total = groups * program.workGroupSize();
    const std::size_t count = std::size_t{total.x} * total.y * total.z;
    Buffer buffer(count * sizeof(glm::uvec4));
    buffer.clear(0xDEADBEEFu);
    buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    program.dispatch(groups);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);

    const std::vector<glm::uvec4> ids = buffer.download<glm::uvec4>();
    ASSERT_EQ(ids.size(), count);
    int failures = 0;
    for (std::size_t index = 0; index < count && failures < 10; ++index) {
        const glm::uvec4 expected(index % total.x, index / total.x % total.y,
                                  index / (std::size_t{total.x} * total.y), 1u);
        if (ids[index] != expected) {
            ++failures;
            ADD_FAILURE() << "index " << index << ": got (" << ids[index].x << ", " << ids[index].y
                          << ", " << ids[index].z << ", " << ids[index].w << "), expected ("
                          << expected.x << ", " << expected.y << ", " << expected.z << ", 1)";
        }
    }
}

TEST_F(GlContextTest, DispatchCoveringRoundsUpAndChecksLimits) {
    const Program program = Program::compute("test/global_id.comp");
    Buffer buffer(std::size_t{8} * 4 * 2 * sizeof(glm::uvec4));
    buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    program.dispatchCovering(glm::uvec3(5, 3, 1));  // 2x2x1 groups of 4x2x2 = 8x4x2
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    const auto ids = buffer.download<glm::uvec4>();
    EXPECT_EQ(ids.back(), glm::uvec4(7, 3, 1, 1));

    try {
        program.dispatch(glm::uvec3(0xFFFFFFFFu, 1, 1));
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_TRUE(contains(error.what(),
                             "program 'test/global_id.comp': dispatch of "
                             "(4294967295, 1, 1) work groups exceeds"))
            << error.what();
    }
    Program graphics = Program::graphics("test/fullscreen.vert", "test/solid.frag");
    EXPECT_THROW(graphics.dispatch(glm::uvec3(1)), Error);
}

TEST_F(GlContextTest, BufferRoundTripClearAndBounds) {
    std::vector<std::uint32_t> values(100);
    for (std::size_t i = 0; i < values.size(); ++i)
        values[i] = static_cast<std::uint32_t>(i * 3);
    Buffer buffer;
    EXPECT_EQ(buffer.id(), 0u);
    buffer.allocate(values);
    EXPECT_EQ(buffer.size(), 400u);
    EXPECT_EQ(buffer.download<std::uint32_t>(), values);

    const std::uint32_t patch[2] = {11, 12};
    buffer.upload(patch, sizeof(patch), 8);
    std::uint32_t readBack[4] = {};
    buffer.download(readBack, sizeof(readBack), 4);
    EXPECT_EQ(readBack[0], 3u);
    EXPECT_EQ(readBack[1], 11u);
    EXPECT_EQ(readBack[2], 12u);
    EXPECT_EQ(readBack[3], 4u * 3);

    buffer.clear(0xFFFFFFFFu);
    for (std::uint32_t value : buffer.download<std::uint32_t>())
        ASSERT_EQ(value, 0xFFFFFFFFu);

    try {
        buffer.upload(patch, sizeof(patch), 396);
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_STREQ(error.what(), "Buffer: upload of 8 bytes at offset 396 exceeds its size 400");
    }
    EXPECT_THROW(Buffer().bindBase(GL_SHADER_STORAGE_BUFFER, 0), Error);
}

TEST_F(GlContextTest, FramebufferClearsAndReadsBack) {
    // Odd sizes catch row padding and swapped width/height.
    Texture2D color(37, 23, GL_RGBA32F);
    Framebuffer framebuffer;
    framebuffer.attachColor(color);
    framebuffer.checkComplete();
    framebuffer.bind();
    EXPECT_EQ(framebuffer.width(), 37);
    EXPECT_EQ(framebuffer.height(), 23);
    const glm::vec4 value(0.25f, -0.5f, 0.75f, 1.5f);  // float formats keep any value exactly
    framebuffer.clearColor(0, value);
    const auto pixels = color.download<glm::vec4>(GL_RGBA, GL_FLOAT);
    ASSERT_EQ(pixels.size(), 37u * 23u);
    for (std::size_t i = 0; i < pixels.size(); ++i)
        ASSERT_EQ(pixels[i], value) << "pixel " << i;
    Framebuffer::bindDefault();
}

TEST_F(GlContextTest, DrawIntoFramebuffer) {
    Texture2D color(16, 8, GL_RGBA8);
    Texture2D depth(16, 8, GL_DEPTH_COMPONENT32F);
    Framebuffer framebuffer;
    framebuffer.attachColor(color);
    framebuffer.attachDepth(depth);
    framebuffer.checkComplete();
    framebuffer.bind();
    framebuffer.clearColor(0, glm::vec4(0.0f));
    framebuffer.clearDepth(1.0f);

    const Program program = Program::graphics("test/fullscreen.vert", "test/solid.frag");
    program.set("color", glm::vec4(1.0f, 0.5f, 0.0f, 1.0f));
    program.set("notInTheShader", 1.0f);  // ignored, as GL ignores location -1
    VertexArray vertexArray;
    vertexArray.bind();
    program.use();
    glDrawArrays(GL_TRIANGLES, 0, 3);

    const auto pixels = color.download<glm::u8vec4>(GL_RGBA, GL_UNSIGNED_BYTE);
    for (std::size_t i = 0; i < pixels.size(); ++i) {
        // 0.5 * 255 = 127.5 rounds to 127 or 128 depending on the driver.
        ASSERT_EQ(pixels[i].r, 255) << "pixel " << i;
        ASSERT_NEAR(pixels[i].g, 128, 1) << "pixel " << i;
        ASSERT_EQ(pixels[i].b, 0) << "pixel " << i;
        ASSERT_EQ(pixels[i].a, 255) << "pixel " << i;
    }
    Framebuffer::bindDefault();
}

TEST_F(GlContextTest, IncompleteFramebufferNamesTheStatus) {
    Texture2D depth(8, 8, GL_DEPTH_COMPONENT32F);
    Framebuffer framebuffer;
    framebuffer.attachColor(depth);  // depth formats are not colour-renderable
    try {
        framebuffer.checkComplete();
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_STREQ(error.what(),
                     "Framebuffer: incomplete (GL_FRAMEBUFFER_INCOMPLETE_ATTACHMENT)");
    }
    EXPECT_THROW(Framebuffer().checkComplete(), Error);
}

TEST_F(GlContextTest, TexturesRoundTrip) {
    Texture3D volume(5, 4, 3, GL_R32F);
    EXPECT_EQ(volume.depth(), 3);
    std::vector<float> voxels(5 * 4 * 3);
    for (std::size_t i = 0; i < voxels.size(); ++i)
        voxels[i] = static_cast<float>(i) * 0.5f;
    volume.upload(GL_RED, GL_FLOAT, voxels);
    EXPECT_EQ(volume.download<float>(GL_RED, GL_FLOAT), voxels);

    // Odd width with one byte per pixel: wrong without tightly packed rows.
    Texture2D mask(7, 3, GL_R8);
    std::vector<std::uint8_t> bytes(7 * 3);
    for (std::size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = static_cast<std::uint8_t>(i * 11);
    mask.upload(GL_RED, GL_UNSIGNED_BYTE, bytes);
    EXPECT_EQ(mask.download<std::uint8_t>(GL_RED, GL_UNSIGNED_BYTE), bytes);

    Texture2D heads(4, 4, GL_R32UI);
    heads.clear(glm::uvec4(0xFFFFFFFFu));
    for (std::uint32_t head : heads.download<std::uint32_t>(GL_RED_INTEGER, GL_UNSIGNED_INT))
        ASSERT_EQ(head, 0xFFFFFFFFu);
    EXPECT_THROW(heads.clear(glm::vec4(0.0f)), Error);

    std::vector<float> tooSmall(3);
    try {
        volume.upload(GL_RED, GL_FLOAT, tooSmall);
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_STREQ(error.what(),
                     "Texture3D: upload of 5x4x3 GL_RED/GL_FLOAT needs 240 bytes, got 12");
    }
    EXPECT_THROW(Texture2D(0, 4, GL_RGBA8), Error);
}

TEST_F(GlContextTest, ObjectsOutlivingTheirContextLeaveOthersAlone) {
    std::optional<Buffer> orphan;
    {
        auto temporary = Context::createHeadless(ContextMode::Surfaceless);
        orphan.emplace(std::size_t{64});
        ASSERT_NE(orphan->id(), 0u);
    }
    // GL names are per context: the shared context may hand out the orphan's number again.
    Buffer mine(64);
    ASSERT_TRUE(glIsBuffer(mine.id()));
    orphan.reset();
    EXPECT_TRUE(glIsBuffer(mine.id())) << "the orphan deleted a name of another context";
}

TEST_F(GlContextTest, TimersReturnNonNegativeTimes) {
    const Program program = Program::compute("test/global_id.comp");
    Buffer buffer(std::size_t{4} * 2 * 2 * 64 * sizeof(glm::uvec4));
    buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 0);

    TimerQuery query;
    EXPECT_THROW(query.milliseconds(), Error);
    query.begin();
    program.dispatch(glm::uvec3(64, 1, 1));
    query.end();
    EXPECT_GE(query.milliseconds(), 0.0);
    EXPECT_TRUE(query.available());

    GpuTimers timers;
    for (int frame = 0; frame < 2; ++frame) {
        timers.begin("first");
        program.dispatch(glm::uvec3(64, 1, 1));
        EXPECT_THROW(timers.begin("nested"), Error);
        timers.end();
        timers.begin("second");
        program.dispatch(glm::uvec3(1, 1, 1));
        timers.end();
        const auto times = timers.collect();
        ASSERT_EQ(times.size(), 2u);
        EXPECT_EQ(times[0].first, "first");
        EXPECT_EQ(times[1].first, "second");
        EXPECT_GE(times[0].second, 0.0);
        EXPECT_GE(times[1].second, 0.0);
    }
    EXPECT_TRUE(timers.collect().empty());
    EXPECT_THROW(timers.end(), Error);
}

}  // namespace
}  // namespace strata::gl
