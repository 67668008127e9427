#pragma once
// Small processors for engine tests: they count their process() and initializeResources()
// calls so tests can check exactly what a plan ran.

#include "core/processor.h"

namespace strata::test {

struct Number {
    static constexpr std::string_view kDataTypeName = "Number";
    double value = 0;
};

struct Text {
    static constexpr std::string_view kDataTypeName = "Text";
    std::string value;
};

class NumberSource : public Processor {
public:
    explicit NumberSource(std::string id)
        : Processor(std::move(id)),
          value_("value", "Value", 1.0, -1e6, 1e6, "The number"),
          shaderLike_("variant", "Variant", 0, 0, 10, "Resource-level property",
                      InvalidationLevel::Resources),
          out_("out") {
        addProperty(value_);
        addProperty(shaderLike_);
        addPort(out_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"NumberSource", "Number Source", "Test", "Emits a number"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override { ++resourceCalls; }
    void process() override {
        ++calls;
        if (fail)
            throw Error("NumberSource: told to fail");
        out_.setData(std::make_shared<Number>(Number{value_.get()}));
    }

    FloatProperty value_;
    IntProperty shaderLike_;
    Outport<Number> out_;
    int calls = 0;
    int resourceCalls = 0;
    bool fail = false;
};

class AddFilter : public Processor {
public:
    explicit AddFilter(std::string id)
        : Processor(std::move(id)),
          offset_("offset", "Offset", 0.0, -1e6, 1e6),
          in_("in"),
          extra_("extra", "", true),
          out_("out") {
        addProperty(offset_);
        addPort(in_);
        addPort(extra_);
        addPort(out_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"AddFilter", "Add Filter", "Test", "Adds an offset"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        ++calls;
        double v = in_.getData()->value + offset_.get();
        if (auto e = extra_.getData())
            v += e->value;
        out_.setData(std::make_shared<Number>(Number{v}));
    }

    FloatProperty offset_;
    Inport<Number> in_;
    Inport<Number> extra_;
    Outport<Number> out_;
    int calls = 0;
};

class SumSink : public Processor {
public:
    explicit SumSink(std::string id)
        : Processor(std::move(id)),
          scale_("scale", "Scale", 1.0, 0.0, 100.0),
          in_("in", "", false) {
        addProperty(scale_);
        addPort(in_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"SumSink", "Sum Sink", "Test", "Sums its inputs"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        ++calls;
        result = 0;
        for (const auto& n : in_.getData())
            result += n->value * scale_.get();
    }

    FloatProperty scale_;
    MultiInport<Number> in_;
    int calls = 0;
    double result = 0;
};

class TextSink : public Processor {
public:
    explicit TextSink(std::string id) : Processor(std::move(id)), in_("in") { addPort(in_); }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"TextSink", "Text Sink", "Test", "Takes text"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {}
    Inport<Text> in_;
};

}  // namespace strata::test
