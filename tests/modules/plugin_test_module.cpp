// plugin_test: the test suite's plugin module (tests/modules/test_modules.cpp). A port type of
// its own (TestLevel), a source of it, and TestFill, which draws it into an image with a compute
// shader found through the module's shader folder.

#include <epoxy/gl.h>

#include <atomic>

#include "core/processor.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "hybrid/module.h"
#include "ports/image_port.h"
#include "test_level.h"

namespace plugin_test {
namespace {

constexpr int kBindingPixels = 0;  // TestFill's only storage block

std::atomic<int> gRegistrations{0};

class TestLevelSource : public strata::Processor {
public:
    explicit TestLevelSource(std::string identifier)
        : Processor(std::move(identifier)),
          level_("level", "Level", 0.5, 0.0, 1.0, "The level it passes on"),
          output_("level", "The level") {
        addProperty(level_);
        addPort(output_);
    }
    static const strata::ProcessorInfo& processorInfo() {
        static const strata::ProcessorInfo info{"TestLevelSource", "Test Level Source", "Test",
                                                "A TestLevel of the given value (plugin_test)."};
        return info;
    }
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        auto level = std::make_shared<TestLevel>();
        level->level = level_.get();
        output_.setData(std::move(level));
    }

private:
    strata::FloatProperty level_;
    TestLevelOutport output_;
};

// Pixel (x, y), row 0 at the top: (level (x + 1) / width, level (y + 1) / height, level, 1).
class TestFill : public strata::Processor {
public:
    explicit TestFill(std::string identifier)
        : Processor(std::move(identifier)),
          size_("size", "Size", {8, 4}, {1, 1}, {256, 256}, "Image width and height"),
          input_("level", "The level to draw"),
          image_("image", "The filled image") {
        addProperty(size_);
        addPort(input_);
        addPort(image_);
    }
    static const strata::ProcessorInfo& processorInfo() {
        static const strata::ProcessorInfo info{
            "TestFill", "Test Fill", "Test",
            "Draws a TestLevel as a ramp image with a compute shader (plugin_test)."};
        return info;
    }
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override {
        programs_ = strata::gl::ProgramCache::compute("plugin_test/fill.comp");
    }
    void process() override {
        strata::gl::Context::shared().makeCurrent();
        const glm::ivec2 size = size_.get();
        auto image = std::make_shared<strata::Image>(size.x, size.y);
        strata::gl::Buffer pixels;
        pixels.allocate(image->color.size() * sizeof(glm::vec4));
        pixels.bindBase(GL_SHADER_STORAGE_BUFFER, kBindingPixels);
        const strata::gl::Program& program =
            programs_.get({{"PLUGIN_TEST_BINDING_PIXELS", std::to_string(kBindingPixels)}});
        program.use();
        program.set("size", size);
        program.set("level", static_cast<float>(input_.getData()->level));
        program.dispatchCovering(glm::uvec3(size.x, size.y, 1));
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        pixels.download(image->color.data(), pixels.size());
        image_.setData(std::move(image));
    }

private:
    strata::IntVec2Property size_;
    TestLevelInport input_;
    strata::ImageOutport image_;
    strata::gl::ProgramCache programs_;
};

void registerPluginTest(strata::ModuleContext& context) {
    ++gRegistrations;
    context.registerProcessor<TestLevelSource>();
    context.registerProcessor<TestFill>();
    context.addShaderDirectory("glsl");
}

}  // namespace
}  // namespace plugin_test

STRATA_MODULE("plugin_test", plugin_test::registerPluginTest)

// How often the loader ran the registration (the tests expect once per process).
extern "C" STRATA_MODULE_EXPORT int plugin_test_registrations() {
    return plugin_test::gRegistrations.load();
}
