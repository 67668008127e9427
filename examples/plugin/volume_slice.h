#pragma once

#include <memory>

#include "core/processor.h"
#include "data/image.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/timer_query.h"
#include "ports/image_port.h"
#include "ports/volume_port.h"

namespace volume_slice {

// An axis-aligned slice of a volume as an image, coloured as the ray caster colours the volume:
// by the transfer function and scalar of its style (VolumeAppearance), or without a style an
// opaque grey ramp over the value range. The plane is perpendicular to index axis `axis` at
// `position` (0: the first sample, 1: the last); the scalar is interpolated trilinearly. Pixels
// lie on the grid's sample positions, `scale` pixels per voxel step, so that the image is
// ((n_u - 1) scale + 1) x ((n_v - 1) scale + 1) for the in-plane axes u, v (x: j, k;
// y: i, k; z: i, j), v growing upwards. Computed by a compute shader
// (glsl/volume_slice/slice.comp, from the module's shader folder) or, for checking, by the
// double-precision CPU reference.
class VolumeSlice : public strata::Processor {
public:
    enum class Axis { X, Y, Z };
    enum class Device { Gpu, Cpu };

    explicit VolumeSlice(std::string identifier);
    ~VolumeSlice() override;

    static const strata::ProcessorInfo& processorInfo();
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override;
    void process() override;
    strata::Json statistics() const override { return statistics_; }

    // Images wider or taller than this are an error.
    static constexpr int kMaxSize = 16384;

private:
    struct Slice;
    strata::Image sliceOnCpu(const Slice& slice, const std::vector<float>& scalars) const;
    strata::Image sliceOnGpu(const Slice& slice);

    strata::EnumProperty<Axis> axis_;
    strata::FloatProperty position_;
    strata::IntProperty scale_;
    strata::EnumProperty<Device> device_;
    strata::VolumeInport input_;
    strata::ImageOutport image_;

    strata::gl::ProgramCache programs_;
    strata::gl::GpuTimers timers_;
    // The scalars on the GPU, kept while the input volume (and its scalar choice) is the same.
    std::shared_ptr<const strata::Volume> uploaded_;
    int uploadedScalar_ = -1;
    strata::gl::Texture3D texture_;
    int uploads_ = 0;
    strata::Json statistics_ = strata::Json::object();
};

}  // namespace volume_slice
