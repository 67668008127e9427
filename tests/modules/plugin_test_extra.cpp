// plugin_test_extra: a second test module that works on the first one's port type
// (test_level.h), so a workspace chains processors of two modules and the built-in ones.

#include "core/processor.h"
#include "hybrid/module.h"
#include "test_level.h"

namespace plugin_test {
namespace {

class TestLevelScale : public strata::Processor {
public:
    explicit TestLevelScale(std::string identifier)
        : Processor(std::move(identifier)),
          factor_("factor", "Factor", 0.5, 0.0, 1.0, "Multiplies the level"),
          input_("input", "A level"),
          output_("output", "The level times the factor") {
        addProperty(factor_);
        addPort(input_);
        addPort(output_);
    }
    static const strata::ProcessorInfo& processorInfo() {
        static const strata::ProcessorInfo info{"TestLevelScale", "Test Level Scale", "Test",
                                                "Scales a TestLevel (plugin_test_extra)."};
        return info;
    }
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        auto level = std::make_shared<TestLevel>();
        level->level = input_.getData()->level * factor_.get();
        output_.setData(std::move(level));
    }

private:
    strata::FloatProperty factor_;
    TestLevelInport input_;
    TestLevelOutport output_;
};

void registerPluginTestExtra(strata::ModuleContext& context) {
    context.registerProcessor<TestLevelScale>();
}

}  // namespace
}  // namespace plugin_test

STRATA_MODULE("plugin_test_extra", plugin_test::registerPluginTestExtra)
