#pragma once

#include <map>

#include "core/processor.h"
#include "gl/shader.h"
#include "gl/timer_query.h"
#include "ports/fragment_list_port.h"
#include "ports/image_port.h"

namespace strata {

// The resolve pass, a compute shader: per pixel, loads the captured fragments, sorts them by
// depth (insertion sort for short lists, shell sort for long ones) and composites them front to
// back with premultiplied colour, then the opaque surface, then the background. Outputs the
// image (colour and the ray depth where the pixel became opaque enough) and the depth
// complexity (fragments per pixel: black -> red, raw counts in the depth channel).
class HybridCompositor : public Processor {
public:
    explicit HybridCompositor(std::string identifier);
    ~HybridCompositor() override;

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override;
    void process() override;
    Json statistics() const override { return statistics_; }

private:
    const gl::Program& resolveProgram(const FragmentList& list);

    ColorAlphaProperty background_;
    IntProperty maxFragments_;
    BoolProperty sort_;
    IntProperty insertionSortMax_;
    FloatProperty terminationOpacity_;
    FloatProperty depthOpacity_;
    FragmentListInport fragments_;
    ImageOutport image_;
    ImageOutport depthComplexity_;

    std::map<std::string, gl::Program> programs_;
    std::unique_ptr<ABufferStorage> empty_;  // bound when a capture stored no fragments
    gl::GpuTimers timers_;
    Json statistics_ = Json::object();
};

}  // namespace strata
