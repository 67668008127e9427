#include "volume_slice.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/strings.h"
#include "gl/context.h"
#include "glsl/volume_slice/bindings.h"
#include "render/volume_raycaster.h"

namespace volume_slice {

using strata::Error;

// What one slice needs, resolved from the properties and the input.
struct VolumeSlice::Slice {
    glm::ivec3 dimensions{0};
    glm::ivec3 axes{0};  // index axis of u, v and w
    int scale = 1;
    double across = 0.0;  // w, the continuous index across the plane
    glm::ivec2 size{0};   // the image
    strata::TransferFunction transferFunction;
    strata::VolumeStyle::Scalar scalar = strata::VolumeStyle::Scalar::Value;
};

namespace {

// The in-plane axes u, v, then w, for the plane perpendicular to `axis`.
glm::ivec3 axesFor(VolumeSlice::Axis axis) {
    if (axis == VolumeSlice::Axis::X)
        return {1, 2, 0};
    if (axis == VolumeSlice::Axis::Y)
        return {0, 2, 1};
    return {0, 1, 2};
}

// An opaque grey ramp over the value range, for volumes without a style.
strata::TransferFunction greyRamp(glm::dvec2 range) {
    if (!(range.y > range.x))
        range.y = range.x + 1.0;
    strata::TransferFunction tf;
    tf.range = range;
    tf.points = {{range.x, {0.0, 0.0, 0.0, 1.0}}, {range.y, {1.0, 1.0, 1.0, 1.0}}};
    return tf;
}

// slice.comp's Point.
struct GpuPoint {
    glm::vec4 color;
    glm::vec4 value;  // x
};
static_assert(sizeof(GpuPoint) == 32);

}  // namespace

const strata::ProcessorInfo& VolumeSlice::processorInfo() {
    static const strata::ProcessorInfo info{
        "VolumeSlice", "Volume Slice", "Volume",
        "An axis-aligned slice of a volume as an image: trilinear samples at the grid's sample "
        "positions (`scale` pixels per voxel step, the second in-plane axis pointing up), "
        "coloured by the volume's transfer function (VolumeAppearance; an opaque grey ramp over "
        "the value range without one), premultiplied. On the GPU, or the double-precision CPU "
        "reference. Example plugin module (examples/plugin)."};
    return info;
}

VolumeSlice::VolumeSlice(std::string identifier)
    : Processor(std::move(identifier)),
      axis_("axis", "Axis", {{Axis::X, "x"}, {Axis::Y, "y"}, {Axis::Z, "z"}}, Axis::Z,
            "The index axis the plane is perpendicular to (x: the image shows j right, k up; "
            "y: i right, k up; z: i right, j up)"),
      position_("position", "Position", 0.5, 0.0, 1.0,
                "Where the plane lies along the axis: 0 the first sample, 1 the last"),
      scale_("scale", "Scale", 1, 1, 16, "Pixels per voxel step in the plane"),
      device_("device", "Device", {{Device::Gpu, "gpu"}, {Device::Cpu, "cpu"}}, Device::Gpu,
              "gpu: compute shader (float32); cpu: the double-precision reference"),
      input_("volume", "The volume to slice (with a style from VolumeAppearance, or none)"),
      image_("image", "The slice, premultiplied linear RGBA; depth +infinity") {
    addProperty(axis_);
    addProperty(position_);
    addProperty(scale_);
    addProperty(device_);
    addPort(input_);
    addPort(image_);
}

VolumeSlice::~VolumeSlice() = default;

void VolumeSlice::initializeResources() {
    programs_ = strata::gl::ProgramCache::compute("volume_slice/slice.comp");
}

void VolumeSlice::process() {
    const auto volume = input_.getData();
    const std::string who = "VolumeSlice '" + identifier() + "'";
    volume->validate(who);

    Slice slice;
    slice.dimensions = volume->dimensions;
    slice.axes = axesFor(axis_.value());
    slice.scale = scale_.get();
    slice.scalar = volume->style ? volume->style->scalar : strata::VolumeStyle::Scalar::Value;
    strata::checkSampledScalar(*volume, slice.scalar, who);
    slice.transferFunction =
        volume->style ? volume->style->transferFunction : greyRamp(volume->valueRange);
    slice.transferFunction.validate(who);
    const int acrossSamples = slice.dimensions[slice.axes.z];
    slice.across = position_.get() * double(acrossSamples - 1);
    for (int a = 0; a < 2; ++a) {
        const long long pixels = (long long)(slice.dimensions[slice.axes[a]] - 1) * slice.scale + 1;
        if (pixels > kMaxSize) {
            throw Error(who + ": a slice of " + std::to_string(slice.dimensions[slice.axes[a]]) +
                        " samples at scale " + std::to_string(slice.scale) + " is " +
                        std::to_string(pixels) + " pixels, more than " + std::to_string(kMaxSize) +
                        "; lower the scale");
        }
        slice.size[a] = static_cast<int>(pixels);
    }

    const std::vector<float> scalars = strata::sampledScalars(*volume, slice.scalar, who);
    statistics_ = strata::Json::object();
    std::shared_ptr<strata::Image> image;
    if (device_.value() == Device::Cpu) {
        image = std::make_shared<strata::Image>(sliceOnCpu(slice, scalars));
    } else {
        if (uploaded_ != volume || uploadedScalar_ != static_cast<int>(slice.scalar)) {
            strata::gl::Context::shared().makeCurrent();
            texture_ = strata::gl::Texture3D(slice.dimensions.x, slice.dimensions.y,
                                             slice.dimensions.z, GL_R32F);
            texture_.upload(GL_RED, GL_FLOAT, scalars);
            uploaded_ = volume;
            uploadedScalar_ = static_cast<int>(slice.scalar);
            ++uploads_;
        }
        image = std::make_shared<strata::Image>(sliceOnGpu(slice));
    }
    statistics_["device"] = device_.get();
    statistics_["size"] = {slice.size.x, slice.size.y};
    statistics_["across"] = slice.across;
    statistics_["uploads"] = uploads_;
    image_.setData(std::move(image));
}

// Pixel (x, y) samples the continuous index u = x / scale, v = (height - 1 - y) / scale in the
// plane and w = across; along each axis the lower corner is floor(c) clamped to [0, n - 2]
// (0 for an axis of one sample) and the weight of the upper corner c - lower. Corners of weight
// 0 are not read, so a non-finite voxel makes transparent exactly the pixels that use it.
strata::Image VolumeSlice::sliceOnCpu(const Slice& slice, const std::vector<float>& scalars) const {
    strata::Image image(slice.size.x, slice.size.y);
    const glm::ivec3 n = slice.dimensions;
    for (int y = 0; y < slice.size.y; ++y) {
        for (int x = 0; x < slice.size.x; ++x) {
            glm::dvec3 c;
            c[slice.axes.x] = double(x) / slice.scale;
            c[slice.axes.y] = double(slice.size.y - 1 - y) / slice.scale;
            c[slice.axes.z] = slice.across;
            glm::ivec3 lower;
            glm::dvec3 f;
            for (int a = 0; a < 3; ++a) {
                lower[a] = std::clamp(static_cast<int>(std::floor(c[a])), 0, std::max(n[a] - 2, 0));
                f[a] = c[a] - lower[a];
            }
            double value = 0.0;
            bool finite = true;
            for (int corner = 0; corner < 8; ++corner) {
                const glm::ivec3 offset(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
                double weight = 1.0;
                for (int a = 0; a < 3; ++a)
                    weight *= offset[a] ? f[a] : 1.0 - f[a];
                if (weight == 0.0)
                    continue;
                const glm::ivec3 at = glm::min(lower + offset, n - 1);
                const double v = scalars[std::size_t(at.x) +
                                         std::size_t(n.x) * (at.y + std::size_t(n.y) * at.z)];
                finite = finite && std::isfinite(v);
                value += weight * v;
            }
            const glm::dvec4 color =
                finite ? slice.transferFunction.sample(value) : glm::dvec4(0.0);
            image.at(x, y) = glm::vec4(glm::dvec3(color) * color.a, color.a);
        }
    }
    return image;
}

strata::Image VolumeSlice::sliceOnGpu(const Slice& slice) {
    strata::gl::Context::shared().makeCurrent();
    std::vector<GpuPoint> points;
    for (const auto& p : slice.transferFunction.points)
        points.push_back({glm::vec4(p.color), glm::vec4(float(p.value), 0.0f, 0.0f, 0.0f)});
    strata::Image image(slice.size.x, slice.size.y);
    strata::gl::Buffer pointBuffer, pixelBuffer;
    pointBuffer.allocate(points);
    pixelBuffer.allocate(image.color.size() * sizeof(glm::vec4));
    pointBuffer.bindBase(GL_SHADER_STORAGE_BUFFER, VOLUME_SLICE_BINDING_POINTS);
    pixelBuffer.bindBase(GL_SHADER_STORAGE_BUFFER, VOLUME_SLICE_BINDING_PIXELS);
    texture_.bindTexture(VOLUME_SLICE_TEXTURE_SCALARS);

    const strata::gl::Program& program = programs_.get({});
    timers_.begin("slice");
    program.use();
    program.set("size", slice.size);
    program.set("axes", slice.axes);
    program.set("dimensions", slice.dimensions);
    program.set("scale", slice.scale);
    program.set("across", static_cast<float>(slice.across));
    program.set("pointCount", static_cast<int>(points.size()));
    program.dispatchCovering(glm::uvec3(slice.size.x, slice.size.y, 1));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    timers_.end();
    pixelBuffer.download(image.color.data(), pixelBuffer.size());
    for (const auto& [pass, ms] : timers_.collect())
        statistics_["gpuMilliseconds"][pass] = ms;
    return image;
}

}  // namespace volume_slice
