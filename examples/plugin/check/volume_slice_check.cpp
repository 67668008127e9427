// volume_slice_check: checks the volume_slice module as Strata loads it (strata::loadModule on
// the built volume_slice.so, so the code under test is the module's, not a second copy).
//
//   volume_slice_check MODULE
//       VolumeSlice on small synthetic volumes, on the GPU and the CPU, against closed-form
//       answers: a linear field is reproduced exactly by trilinear interpolation, so every
//       pixel's value is known without the module's own reference; and a non-finite voxel
//       makes transparent exactly the pixels that use it.
//   volume_slice_check MODULE WORKSPACE SLICE IMAGE.exr
//       Loads WORKSPACE with the module, runs processor SLICE on the double-precision CPU
//       reference and compares it pixel by pixel with IMAGE.exr, that processor's GPU output
//       written by `strata run`.
// Prints the first failing pixel and exits 1 on a mismatch.

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "hybrid/hybrid_module.h"
#include "hybrid/module_loader.h"
#include "io/image_io.h"
#include "ports/image_port.h"
#include "ports/volume_port.h"

namespace {

using strata::Image;
using strata::Volume;

// Hands the check's volume to the network.
class CheckVolume : public strata::Processor {
public:
    explicit CheckVolume(std::string identifier)
        : Processor(std::move(identifier)), output_("volume", "The check's volume") {
        addPort(output_);
    }
    static const strata::ProcessorInfo& processorInfo() {
        static const strata::ProcessorInfo info{"CheckVolume", "Check Volume", "Check",
                                                "The volume volume_slice_check made."};
        return info;
    }
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void set(std::shared_ptr<const Volume> volume) {
        volume_ = std::move(volume);
        invalidate(strata::InvalidationLevel::Output);
    }
    void process() override { output_.setData(volume_); }

private:
    std::shared_ptr<const Volume> volume_;
    strata::VolumeOutport output_;
};

const Image& outputOf(const strata::Processor& slice) {
    const auto* port = dynamic_cast<const strata::ImageOutport*>(slice.outport("image"));
    if (!port || !port->getData())
        throw strata::Error(slice.identifier() + " made no image");
    return *port->getData();
}

// value(i, j, k) = 1 + 2 i + 3 j + 5 k: linear, so trilinear interpolation reproduces it.
double linear(const glm::dvec3& index) {
    return 1.0 + 2.0 * index.x + 3.0 * index.y + 5.0 * index.z;
}

std::shared_ptr<Volume> linearVolume(glm::ivec3 dimensions) {
    auto volume = std::make_shared<Volume>();
    volume->dimensions = dimensions;
    volume->format = strata::VoxelFormat::Float32;
    volume->bytes.resize(volume->voxelCount() * sizeof(float));
    auto* values = reinterpret_cast<float*>(volume->bytes.data());
    for (int k = 0; k < dimensions.z; ++k)
        for (int j = 0; j < dimensions.y; ++j)
            for (int i = 0; i < dimensions.x; ++i)
                values[i + dimensions.x * (j + dimensions.y * k)] =
                    static_cast<float>(linear(glm::dvec3(i, j, k)));
    volume->updateStatistics();
    return volume;
}

int failures = 0;

bool near(const glm::vec4& a, const glm::dvec4& b, double tolerance) {
    for (int c = 0; c < 4; ++c) {
        if (!(std::abs(double(a[c]) - b[c]) <= tolerance))
            return false;
    }
    return true;
}

void fail(const std::string& what) {
    std::fprintf(stderr, "FAIL %s\n", what.c_str());
    ++failures;
}

std::string text(const glm::dvec4& c) {
    char buffer[128];
    std::snprintf(buffer, sizeof buffer, "(%.7g, %.7g, %.7g, %.7g)", c.r, c.g, c.b, c.a);
    return buffer;
}

// Every axis, position and scale on both devices, against the closed form.
void checkLinearField(const strata::ProcessorFactory& factory) {
    strata::Network network;
    auto& input = network.emplace<CheckVolume>("input");
    network.add(factory.create("VolumeSlice", "slice"));
    network.connect("input.volume", "slice.volume");
    strata::Processor& slice = network.get("slice");

    const glm::ivec3 n(5, 4, 3);  // a different count per axis catches swapped axes
    auto volume = linearVolume(n);
    auto style = std::make_shared<strata::VolumeStyle>();
    style->transferFunction.range = {1.0, 28.0};
    style->transferFunction.points = {
        {1.0, {0.0, 0.2, 1.0, 0.1}}, {10.0, {1.0, 0.5, 0.0, 0.8}}, {28.0, {1.0, 1.0, 1.0, 1.0}}};
    volume->style = style;
    input.set(volume);

    const char* axes[] = {"x", "y", "z"};
    const glm::ivec3 planeAxes[] = {{1, 2, 0}, {0, 2, 1}, {0, 1, 2}};
    const strata::ExecutionPlan plan = network.compile({"slice"});
    int checked = 0;
    for (const char* device : {"gpu", "cpu"}) {
        // GPU: float32 arithmetic on values up to 28, a few ulps of 28 after the interpolation,
        // under 1e-5 of the transfer function's span. CPU: doubles, rounded once to the image's
        // float32 (half an ulp of 1, 6e-8).
        const double tolerance = std::strcmp(device, "gpu") == 0 ? 1e-5 : 1e-7;
        slice.property("device")->setJson(device, "check");
        for (int a = 0; a < 3; ++a) {
            for (double position : {0.0, 0.37, 1.0}) {
                for (int scale : {1, 3}) {
                    slice.property("axis")->setJson(axes[a], "check");
                    slice.property("position")->setJson(position, "check");
                    slice.property("scale")->setJson(scale, "check");
                    plan.run();
                    const Image& image = outputOf(slice);
                    const glm::ivec3 ax = planeAxes[a];
                    const int width = (n[ax.x] - 1) * scale + 1;
                    const int height = (n[ax.y] - 1) * scale + 1;
                    const std::string which = std::string(device) + " axis " + axes[a] +
                                              " position " + std::to_string(position) + " scale " +
                                              std::to_string(scale);
                    if (image.width != width || image.height != height) {
                        fail(which + ": image " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + ", expected " + std::to_string(width) +
                             "x" + std::to_string(height));
                        continue;
                    }
                    for (int y = 0; y < height; ++y) {
                        for (int x = 0; x < width; ++x) {
                            glm::dvec3 index;
                            index[ax.x] = double(x) / scale;
                            index[ax.y] = double(height - 1 - y) / scale;
                            index[ax.z] = position * (n[ax.z] - 1);
                            const glm::dvec4 c = style->transferFunction.sample(linear(index));
                            const glm::dvec4 expected(glm::dvec3(c) * c.a, c.a);
                            if (!near(image.at(x, y), expected, tolerance)) {
                                fail(which + ": pixel (" + std::to_string(x) + ", " +
                                     std::to_string(y) + ") is " + text(image.at(x, y)) +
                                     ", expected " + text(expected));
                                return;
                            }
                            ++checked;
                        }
                    }
                }
            }
        }
    }
    std::printf("linear field: %d pixels on both devices match the closed form\n", checked);
}

// One NaN voxel: only the pixels that interpolate it are transparent; without a style, the grey
// ramp spans the finite values.
void checkNonFinite(const strata::ProcessorFactory& factory) {
    strata::Network network;
    auto& input = network.emplace<CheckVolume>("input");
    network.add(factory.create("VolumeSlice", "slice"));
    network.connect("input.volume", "slice.volume");
    strata::Processor& slice = network.get("slice");
    auto volume = linearVolume({4, 3, 2});
    reinterpret_cast<float*>(volume->bytes.data())[1 + 4 * 1] = std::nanf("");  // (1, 1, 0)
    volume->updateStatistics();
    input.set(volume);
    const strata::ExecutionPlan plan = network.compile({"slice"});
    for (const char* device : {"gpu", "cpu"}) {
        for (double position : {0.0, 0.5, 1.0}) {
            slice.property("device")->setJson(device, "check");
            slice.property("position")->setJson(position, "check");
            plan.run();
            const Image& image = outputOf(slice);
            for (int y = 0; y < image.height; ++y) {
                for (int x = 0; x < image.width; ++x) {
                    // (1, 1) is row 3 - 1 - 1 = 1; the far slice (position 1) does not use it.
                    const bool usesNan = x == 1 && y == 1 && position < 1.0;
                    const float alpha = image.at(x, y).a;
                    const double value = linear({x, 2 - y, position});
                    // The finite values span 1 + 0 ... 1 + 2*3 + 3*2 + 5 = 18 (the NaN is not
                    // counted), so the ramp is (v - 1) / 17, opaque.
                    const double grey = (value - 1.0) / 17.0;
                    const glm::dvec4 expected =
                        usesNan ? glm::dvec4(0.0) : glm::dvec4(grey, grey, grey, 1.0);
                    if (!near(image.at(x, y), expected, 1e-5)) {
                        fail(std::string(device) + " NaN voxel, position " +
                             std::to_string(position) + ": pixel (" + std::to_string(x) + ", " +
                             std::to_string(y) + ") alpha " + std::to_string(alpha) + " is " +
                             text(image.at(x, y)) + ", expected " + text(expected));
                        return;
                    }
                }
            }
        }
    }
    std::printf("non-finite voxel: transparent exactly where it is used, on both devices\n");
}

// The workspace's slice on the CPU reference against the GPU image `strata run` wrote.
void compareWithRun(const strata::ProcessorFactory& factory, const std::string& workspace,
                    const std::string& sliceId, const std::string& imageFile) {
    strata::Network network;
    strata::Workspace::load(network, factory, workspace);
    network.property(sliceId + ".device").setJson("cpu", "check");
    network.compile({sliceId}).run();
    const Image& reference = outputOf(network.get(sliceId));
    const Image gpu = strata::readImage(imageFile, "volume_slice_check");
    if (gpu.width != reference.width || gpu.height != reference.height) {
        fail(imageFile + ": " + std::to_string(gpu.width) + "x" + std::to_string(gpu.height) +
             ", the reference is " + std::to_string(reference.width) + "x" +
             std::to_string(reference.height));
        return;
    }
    // float32 interpolation of 8-bit values (up to 255) on the GPU against doubles: a few ulps
    // of 255, about 1e-4 of a transfer function spanning ten data units; colours are in [0, 1].
    const double tolerance = 1e-4;
    double worst = 0.0, sum = 0.0;
    int worstX = 0, worstY = 0;
    for (int y = 0; y < gpu.height; ++y) {
        for (int x = 0; x < gpu.width; ++x) {
            for (int c = 0; c < 4; ++c) {
                const double d = std::abs(double(gpu.at(x, y)[c]) - double(reference.at(x, y)[c]));
                sum += d;
                if (d > worst || std::isnan(d)) {
                    worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
                    worstX = x;
                    worstY = y;
                }
            }
        }
    }
    const double mean = sum / (4.0 * gpu.width * gpu.height);
    double opaque = 0.0;
    for (const auto& c : gpu.color)
        opaque += c.a > 0.5 ? 1.0 : 0.0;
    std::printf("%s: %dx%d, %.0f%% opaque, GPU vs CPU reference: max %.3g at (%d, %d), mean %.3g\n",
                imageFile.c_str(), gpu.width, gpu.height, 100.0 * opaque / gpu.color.size(), worst,
                worstX, worstY, mean);
    if (worst > tolerance)
        fail(imageFile + ": pixel (" + std::to_string(worstX) + ", " + std::to_string(worstY) +
             ") differs by " + std::to_string(worst) + " from the CPU reference");
    if (opaque == 0.0)
        fail(imageFile + ": no opaque pixel: the slice shows nothing");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2 && argc != 5) {
        std::fprintf(stderr, "usage: volume_slice_check MODULE [WORKSPACE SLICE IMAGE.exr]\n");
        return 2;
    }
    try {
        strata::ProcessorFactory factory;
        strata::registerHybridModule(factory);
        factory.registerProcessor<CheckVolume>();
        const strata::LoadedModule module = strata::loadModule(argv[1], factory);
        std::printf("loaded module %s from %s (Strata %s)\n", module.name.c_str(),
                    module.file.c_str(), module.strataVersion.c_str());
        if (argc == 2) {
            checkLinearField(factory);
            checkNonFinite(factory);
        } else {
            compareWithRun(factory, argv[2], argv[3], argv[4]);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "volume_slice_check: error: %s\n", e.what());
        return 1;
    }
    if (failures > 0)
        return 1;
    std::printf("volume_slice_check passed\n");
    return 0;
}
