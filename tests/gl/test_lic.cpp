// LicVolume on the GPU (glsl/lic/lic.comp) against the double-precision reference
// (modules/algorithm/lic.h): the same field, noise and parameters, compared voxel by voxel with
// stated tolerances; the hard inputs (zero vectors, critical points, flow leaving the domain,
// NaN/Inf, huge magnitudes); and the engine's caching of the LIC volume.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "../unit/flow/flow_test_support.h"
#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "processors/flow/lic_volume.h"
#include "processors/flow/noise_volume.h"
#include "processors/flow/stream_tubes.h"
#include "processors/geometry/iso_surface.h"
#include "processors/mesh/mesh_appearance.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "processors/volume/volume_appearance.h"
#include "render_fixture.h"

namespace strata {
namespace {

using test::makeScalarVolume;
using test::makeVectorVolume;

std::shared_ptr<Volume> whiteNoiseVolume(glm::ivec3 dims, std::uint64_t seed = 11) {
    const NoiseGrid g = whiteNoise(dims, seed);
    return makeScalarVolume(
        dims, [&](glm::dvec3 p) { return g.values[g.index(int(p.x), int(p.y), int(p.z))]; });
}

struct LicNetwork {
    Network network;
    test::VolumeInput* vectors;
    test::VolumeInput* noise;
    LicVolume* lic;
    test::Capture<Volume>* capture;
    LicNetwork() {
        vectors = &network.emplace<test::VolumeInput>("vectors");
        noise = &network.emplace<test::VolumeInput>("noise");
        lic = &network.emplace<LicVolume>("lic");
        capture = &network.emplace<test::Capture<Volume>>("capture");
        network.connect("vectors.volume", "lic.vectors");
        network.connect("noise.volume", "lic.noise");
        network.connect("lic.volume", "capture.input");
    }
    void set(const LicParameters& p, double scale = 1.0) {
        lic->property("integrator")
            ->setJson(p.integrator == LicIntegrator::Rk4 ? "rk4" : "euler", "t");
        lic->property("kernel")->setJson(p.kernel == LicKernel::Hann ? "hann" : "box", "t");
        lic->property("contrast")
            ->setJson(p.contrast == LicContrast::Normalize ? "normalize" : "none", "t");
        lic->property("contrastDeviation")->setJson(p.contrastDeviation, "t");
        if (p.metric == LicMetric::World) {
            // length / step: the steps and step the reference is given.
            lic->property("units")->setJson("world", "t");
            lic->property("stepLength")->resetToDefault();
            lic->property("steps")->resetToDefault();
            lic->property("length")->setJson(p.stepLength * p.steps, "t");
            lic->property("step")->setJson(p.stepLength, "t");
        } else {
            lic->property("units")->setJson("voxels", "t");
            lic->property("length")->resetToDefault();
            lic->property("step")->resetToDefault();
            lic->property("stepLength")->setJson(p.stepLength, "t");
            lic->property("steps")->setJson(p.steps, "t");
        }
        lic->property("normalize")->setJson(p.normalize, "t");
        lic->property("minSpeed")->setJson(p.minSpeed, "t");
        lic->property("scale")->setJson(scale, "t");
    }
    const Volume& run(std::shared_ptr<const Volume> v, std::shared_ptr<const Volume> n) {
        vectors->set(std::move(v));
        noise->set(std::move(n));
        network.compile().run();
        return *capture->data;
    }
};

struct Difference {
    double maxIntensity = 0;
    double maxSpeedRelative = 0;
    std::size_t nonFinite = 0;
};

// Compares every voxel; the first one past a tolerance is reported with its index and values.
Difference compare(const Volume& gpu, const Volume& cpu, double intensityTolerance,
                   double speedTolerance) {
    EXPECT_EQ(gpu.dimensions, cpu.dimensions);
    EXPECT_EQ(gpu.components, 2);
    Difference d;
    bool reported = false;
    for (int z = 0; z < cpu.dimensions.z; ++z) {
        for (int y = 0; y < cpu.dimensions.y; ++y) {
            for (int x = 0; x < cpu.dimensions.x; ++x) {
                const double gi = gpu.value(x, y, z, 0), ci = cpu.value(x, y, z, 0);
                const double gs = gpu.value(x, y, z, 1), cs = cpu.value(x, y, z, 1);
                if (!std::isfinite(gi) || !std::isfinite(gs))
                    ++d.nonFinite;
                const double di = std::abs(gi - ci);
                const double ds = std::abs(gs - cs) / std::max(std::abs(cs), 1e-30);
                d.maxIntensity = std::max(d.maxIntensity, di);
                d.maxSpeedRelative =
                    std::max(d.maxSpeedRelative, std::abs(gs - cs) <= 1e-30 ? 0.0 : ds);
                if (!reported && (!(di <= intensityTolerance) ||
                                  !(std::abs(gs - cs) <= speedTolerance * std::abs(cs) + 1e-30))) {
                    ADD_FAILURE() << "voxel (" << x << ", " << y << ", " << z << "): GPU (" << gi
                                  << ", " << gs << "), CPU (" << ci << ", " << cs << ")";
                    reported = true;
                }
            }
        }
    }
    return d;
}

// A curved, non-linear 3D flow with varying speed and a critical line at the centre axis.
glm::dvec3 swirl(glm::dvec3 p) {
    const glm::dvec3 c(11.5);
    return {-(p.y - c.y) + 0.3 * std::sin(p.z / 3), (p.x - c.x) + 0.2 * std::cos(p.x / 4),
            1.5 * std::sin(p.y / 5)};
}

struct GpuCase {
    const char* name;
    LicIntegrator integrator;
    LicKernel kernel;
    bool normalize;
    double scale;
    LicMetric metric = LicMetric::Index;
    LicContrast contrast = LicContrast::None;
    glm::dvec3 spacing{1.0};
};

class LicGpu : public ::testing::TestWithParam<GpuCase> {};

// Tolerance: the GPU integrates in float. Positions (up to 23 voxels) carry relative rounding
// of 6e-8 per operation, white noise changes by at most about 1 per noise voxel, and an
// intensity is a mean of up to 41 such samples; on llvmpipe the largest difference seen over
// these variants is 1.5e-6. 2e-5 leaves an order of magnitude for other drivers' rounding
// (fused multiply-adds) without letting a wrong sample through (one sample of 41 off by 0.1
// moves the mean by 2.4e-3). Speeds: float interpolation, relative 1e-5 (seen: 5.2e-7).
constexpr double kIntensityTolerance = 2e-5;
constexpr double kSpeedTolerance = 1e-5;

TEST_P(LicGpu, MatchesTheCpuReference) {
    const GpuCase& c = GetParam();
    // The swirl in world coordinates (index * spacing), so other spacings change the grid only.
    const auto vectors = makeVectorVolume(
        {24, 24, 24}, [&](glm::dvec3 p) { return swirl(p * c.spacing / c.spacing.y); }, c.spacing);
    const auto noise = whiteNoiseVolume({20, 20, 20});
    LicParameters params;
    params.integrator = c.integrator;
    params.kernel = c.kernel;
    params.normalize = c.normalize;
    params.metric = c.metric;
    params.contrast = c.contrast;
    params.stepLength = 0.5;
    params.steps = 20;
    LicNetwork net;
    net.set(params, c.scale);
    const Volume& gpu = net.run(vectors, noise);
    const glm::ivec3 outDims = licOutputDimensions(vectors->dimensions, c.scale);
    const auto cpu = licVolumeReference(*vectors, *noise, params, outDims);
    // Normalised intensities are (mean - noise mean) x gain x contrastDeviation / deviation + a
    // shift: the mean's tolerance scaled by the largest such factor, twice (the shift is an
    // average of the same differences).
    double tolerance = kIntensityTolerance;
    if (c.contrast == LicContrast::Normalize) {
        const auto raw = licRawReference(*vectors, *noise, params, outDims);
        std::vector<float> out;
        const LicContrastStatistics stats =
            licApplyContrast(raw, LicNoiseField(*noise).mean(), params, out);
        double gain = 0;
        for (const LicRawVoxel& v : raw)
            gain = std::max(gain, double(v.gain));
        tolerance *= 2 * gain * params.contrastDeviation / stats.deviation;
        EXPECT_NEAR(net.lic->statistics()["contrast"]["deviation"].get<double>(), stats.deviation,
                    1e-4 * stats.deviation);
    }
    const Difference d = compare(gpu, *cpu, tolerance, kSpeedTolerance);
    EXPECT_EQ(d.nonFinite, 0u);
    std::printf("[ %s ] max |intensity difference| %.3g, max relative speed difference %.3g\n",
                c.name, d.maxIntensity, d.maxSpeedRelative);
    // The timings are reported, not judged (llvmpipe's GPU timer reads 0 for compute): they
    // are there and are numbers.
    EXPECT_TRUE(net.lic->statistics()["gpuMilliseconds"].is_number());
    EXPECT_TRUE(net.lic->statistics()["dispatchMilliseconds"].is_number());
}

INSTANTIATE_TEST_SUITE_P(
    Variants, LicGpu,
    ::testing::Values(GpuCase{"Rk4Box", LicIntegrator::Rk4, LicKernel::Box, true, 1.0},
                      GpuCase{"EulerBox", LicIntegrator::Euler, LicKernel::Box, true, 1.0},
                      GpuCase{"Rk4Hann", LicIntegrator::Rk4, LicKernel::Hann, true, 1.0},
                      GpuCase{"EulerHannUnnormalized", LicIntegrator::Euler, LicKernel::Hann, false,
                              1.0},
                      GpuCase{"Rk4Scaled", LicIntegrator::Rk4, LicKernel::Box, true, 1.5},
                      // World units on an anisotropic grid: the world metric's normalisation.
                      GpuCase{"Rk4WorldAnisotropic",
                              LicIntegrator::Rk4,
                              LicKernel::Hann,
                              true,
                              1.0,
                              LicMetric::World,
                              LicContrast::None,
                              {0.5, 1.0, 2.0}},
                      // (With spacing 2 along z a trace of the last layer grazes the border
                      // and one step lands within float rounding of the slack, where float and
                      // double may stop one step apart: a border case, not this variant's.)
                      GpuCase{"EulerWorldUnnormalized",
                              LicIntegrator::Euler,
                              LicKernel::Box,
                              false,
                              1.0,
                              LicMetric::World,
                              LicContrast::None,
                              {0.5, 1.0, 1.0}},
                      GpuCase{"Rk4WorldContrast",
                              LicIntegrator::Rk4,
                              LicKernel::Hann,
                              true,
                              1.5,
                              LicMetric::World,
                              LicContrast::Normalize,
                              {0.7, 0.7, 1.4}}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(LicGpuUniform, EqualsTheOneDimensionalBoxFilter) {
    // Uniform flow along +x, unit steps: samples on grid points, the LIC is the truncated box
    // filter of the noise along x (computed here from the noise values directly).
    const auto vectors =
        makeVectorVolume({16, 6, 5}, [](glm::dvec3) { return glm::dvec3(0.7, 0, 0); });
    const auto noise = whiteNoiseVolume({16, 6, 5});
    LicParameters params;
    params.stepLength = 1.0;
    params.steps = 5;
    LicNetwork net;
    net.set(params);
    const Volume& gpu = net.run(vectors, noise);
    for (int z = 0; z < 5; ++z) {
        for (int y = 0; y < 6; ++y) {
            for (int x = 0; x < 16; ++x) {
                double sum = 0;
                int n = 0;
                for (int s = -5; s <= 5; ++s) {
                    if (x + s < 0 || x + s > 15)
                        continue;
                    sum += noise->value(x + s, y, z);
                    ++n;
                }
                // float sums of up to 11 values in [0, 1).
                ASSERT_NEAR(gpu.value(x, y, z, 0), sum / n, 1e-6) << x << " " << y << " " << z;
            }
        }
    }
}

struct HardCase {
    const char* name;
    std::function<glm::dvec3(glm::dvec3)> field;
};

class LicGpuHardInputs : public ::testing::TestWithParam<HardCase> {};

TEST_P(LicGpuHardInputs, FiniteAndEqualToTheReference) {
    const auto vectors = makeVectorVolume({16, 16, 8}, GetParam().field);
    const auto noise = whiteNoiseVolume({16, 16, 8}, 5);
    LicParameters params;
    params.steps = 15;
    LicNetwork net;
    net.set(params);
    const Volume& gpu = net.run(vectors, noise);
    const auto cpu = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    const Difference d = compare(gpu, *cpu, kIntensityTolerance, kSpeedTolerance);
    EXPECT_EQ(d.nonFinite, 0u);
    EXPECT_EQ(gpu.nonFiniteCount, 0u);
}

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

INSTANTIATE_TEST_SUITE_P(
    Cases, LicGpuHardInputs,
    ::testing::Values(
        HardCase{"ZeroVectors", [](glm::dvec3) { return glm::dvec3(0.0); }},
        // Rotation about (7.5, 7.5): the critical line falls between voxels; and about (7, 7):
        // exactly on voxels.
        HardCase{"CriticalLineBetweenVoxels",
                 [](glm::dvec3 p) { return glm::dvec3(-(p.y - 7.5), p.x - 7.5, 0); }},
        HardCase{"CriticalLineOnVoxels",
                 [](glm::dvec3 p) { return glm::dvec3(-(p.y - 7), p.x - 7, 0); }},
        // A source: every trace leaves the domain.
        HardCase{"LeavingTheDomain", [](glm::dvec3 p) { return p - glm::dvec3(7.5, 7.5, 3.5); }},
        HardCase{"NanAndInfVectors",
                 [](glm::dvec3 p) {
                     if (p.x == 4 && p.y == 5)
                         return glm::dvec3(kNan, 0, 0);
                     if (p.x == 10 && p.z == 2)
                         return glm::dvec3(1, kInf, 0);
                     if (p.y == 12)
                         return glm::dvec3(-kInf, 0, 0);
                     return glm::dvec3(1, 0.4, 0.1);
                 }},
        // Components up to 2e38 (|v|^2 overflows a float) and down to 1e-30.
        HardCase{"HugeMagnitudes",
                 [](glm::dvec3 p) { return glm::dvec3(-(p.y - 7.5), p.x - 7.5, 1) * 2.5e37; }},
        HardCase{"TinyMagnitudes",
                 [](glm::dvec3 p) { return glm::dvec3(-(p.y - 7.5), p.x - 7.5, 1) * 1e-30; }}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(LicGpuMinSpeed, SlowRegionsAreEmpty) {
    // Speed = x along +x; minSpeed 3.5: voxels x <= 3 are empty, traces stop before x = 3.5.
    const auto vectors =
        makeVectorVolume({10, 3, 3}, [](glm::dvec3 p) { return glm::dvec3(p.x, 0, 0); });
    const auto noise = whiteNoiseVolume({10, 3, 3});
    LicParameters params;
    params.stepLength = 1.0;
    params.steps = 4;
    params.minSpeed = 3.5;
    LicNetwork net;
    net.set(params);
    const Volume& gpu = net.run(vectors, noise);
    const auto cpu = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
    compare(gpu, *cpu, 1e-6, kSpeedTolerance);
    for (int x = 0; x <= 3; ++x)
        EXPECT_EQ(gpu.value(x, 1, 1, 0), 0.0) << x;
    EXPECT_FLOAT_EQ(float(gpu.value(3, 1, 1, 1)), 3.0f);
}

TEST(LicGpuErrors, WrongComponentCountsAreNamed) {
    LicNetwork net;
    const auto scalar = makeScalarVolume({4, 4, 4}, [](glm::dvec3) { return 1.0; });
    const auto vectors = makeVectorVolume({4, 4, 4}, [](glm::dvec3) { return glm::dvec3(1.0); });
    const auto message = [&](std::shared_ptr<const Volume> v, std::shared_ptr<const Volume> n) {
        try {
            net.run(std::move(v), std::move(n));
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message(scalar, scalar),
              "processor 'lic' (LicVolume) failed: LicVolume: vectors 'test' has 1 components, "
              "expected 3");
    EXPECT_EQ(
        message(vectors, vectors),
        "processor 'lic' (LicVolume) failed: LicVolume: noise 'test' has 3 components, expected 1");
}

TEST(LicGpuErrors, OutputLargerThanTheDriverAllowsIsNamed) {
    // Vectors half the driver's 3D texture limit long, at scale 4: the output would be twice
    // the limit.
    gl::Context::shared().makeCurrent();
    GLint limit = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &limit);
    const int n = limit / 2 + 1;
    LicNetwork net;
    net.set(LicParameters{}, 4.0);
    const auto vectors =
        makeVectorVolume({n, 2, 2}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); });
    try {
        net.run(vectors, whiteNoiseVolume({4, 4, 4}));
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "processor 'lic' (LicVolume) failed: LicVolume: output volume " +
                      std::to_string(4 * (n - 1) + 1) + "x5x5 exceeds GL_MAX_3D_TEXTURE_SIZE " +
                      std::to_string(limit));
    }
}

TEST(LicGpuNoise, NonFiniteNoiseCountsAsZero) {
    const auto vectors =
        makeVectorVolume({12, 6, 6}, [](glm::dvec3) { return glm::dvec3(1, 0.2, 0); });
    const auto clean = whiteNoiseVolume({12, 6, 6});
    const auto zeroed = makeScalarVolume({12, 6, 6}, [&](glm::dvec3 p) {
        return p.x == 5 && p.y == 3 ? 0.0 : clean->value(int(p.x), int(p.y), int(p.z));
    });
    const auto bad = makeScalarVolume({12, 6, 6}, [&](glm::dvec3 p) {
        return p.x == 5 && p.y == 3 ? std::numeric_limits<double>::quiet_NaN()
                                    : clean->value(int(p.x), int(p.y), int(p.z));
    });
    LicNetwork net;
    net.set(LicParameters{});
    const std::vector<std::uint8_t> expected = net.run(vectors, zeroed).bytes;
    const Volume& gpu = net.run(vectors, bad);
    EXPECT_EQ(gpu.nonFiniteCount, 0u);
    EXPECT_EQ(gpu.bytes, expected);
    compare(gpu, *licVolumeReference(*vectors, *bad, LicParameters{}, vectors->dimensions),
            kIntensityTolerance, kSpeedTolerance);
}

// The LIC volume is upstream of everything that depends on the camera or on colours, so the
// engine must not recompute it when only those change.
TEST(LicCaching, CameraAndTransferFunctionChangesDoNotRecomputeTheLic) {
    Network network;
    auto& vectors = network.emplace<test::VolumeInput>("vectors");
    auto& noise = network.emplace<NoiseVolume>("noise");
    auto& lic = network.emplace<LicVolume>("lic");
    auto& iso = network.emplace<IsoSurface>("iso");
    auto& look = network.emplace<MeshAppearance>("look");
    auto& licLook = network.emplace<VolumeAppearance>("licLook");
    auto& tubes = network.emplace<StreamTubes>("tubes");
    auto& collect = network.emplace<FragmentCollector>("collect");
    network.emplace<HybridCompositor>("compose");
    network.emplace<test::ImageCapture>("capture");
    network.connect("vectors.volume", "lic.vectors");
    network.connect("noise.volume", "lic.noise");
    network.connect("lic.volume", "iso.volume");
    network.connect("iso.mesh", "look.input");
    network.connect("look.output", "collect.meshes");
    network.connect("vectors.volume", "tubes.vectors");
    network.connect("tubes.mesh", "collect.meshes");
    network.connect("collect.fragments", "compose.fragments");
    network.connect("lic.volume", "licLook.input");
    network.connect("licLook.output", "compose.volumes");
    network.connect("compose.image", "capture.image");
    vectors.set(makeVectorVolume(
        {16, 16, 8}, [](glm::dvec3 p) { return glm::dvec3(-(p.y - 7.5), p.x - 7.5, 0.5); }));
    noise.property("featureSize")->setJson(0.2, "t");  // halton: voxels of 0.2 / 3, 16^3
    iso.property("isoValue")->setJson(0.5, "t");
    look.property("opacity")->setJson(0.4, "t");
    licLook.property("scalar")->setJson("x", "t");  // component 0: the LIC intensity
    tubes.property("seeds")->setJson(5, "t");
    collect.size().set({32, 32});
    Camera camera;
    camera.from = {7.5, 7.5, 40};
    camera.to = {7.5, 7.5, 3.5};
    collect.camera().set(camera);

    const RunStatistics first = network.compile().run();
    for (const char* id :
         {"vectors", "noise", "lic", "iso", "look", "licLook", "tubes", "collect", "compose"}) {
        EXPECT_TRUE(first.didRun(id)) << id;
    }
    EXPECT_TRUE(network.compile().run().ran.empty());  // nothing changed, nothing runs

    camera.from = {30, 7.5, 30};
    collect.camera().set(camera);
    RunStatistics s = network.compile().run();
    EXPECT_FALSE(s.didRun("lic"));
    EXPECT_FALSE(s.didRun("noise"));
    EXPECT_FALSE(s.didRun("tubes"));
    EXPECT_TRUE(s.didRun("collect"));
    EXPECT_TRUE(s.didRun("compose"));

    // The ray-cast LIC volume's transfer function.
    licLook.property("transferFunction")
        ->setJson(Json{{"range", {0, 1}}, {"points", {{0, 0, 0, 0, 0}, {1, 1, 0.8, 0.2, 0.6}}}},
                  "t");
    s = network.compile().run();
    EXPECT_FALSE(s.didRun("lic"));
    EXPECT_TRUE(s.didRun("licLook"));
    EXPECT_TRUE(s.didRun("compose"));
    EXPECT_FALSE(s.didRun("collect"));

    // A mesh colour map downstream of the LIC's iso-surface.
    look.property("scalarMap")
        ->setJson(Json{{"range", {0, 1}}, {"points", {{0, 1, 0, 0, 1}, {1, 0, 0, 1, 1}}}}, "t");
    s = network.compile().run();
    EXPECT_FALSE(s.didRun("lic"));
    EXPECT_FALSE(s.didRun("iso"));
    EXPECT_TRUE(s.didRun("look"));

    tubes.property("colorMap")
        ->setJson(Json{{"range", {0, 10}}, {"points", {{0, 1, 1, 0, 1}}}}, "t");
    s = network.compile().run();
    EXPECT_FALSE(s.didRun("lic"));
    EXPECT_TRUE(s.didRun("tubes"));

    // A LIC property does recompute the LIC (and what follows), but not the noise.
    lic.property("length")->setJson(5.0, "t");
    s = network.compile().run();
    EXPECT_TRUE(s.didRun("lic"));
    EXPECT_TRUE(s.didRun("iso"));
    EXPECT_FALSE(s.didRun("noise"));
}

// World units and the old voxel properties: each system refuses the other's, the error says
// which; a workspace entry from before units existed loads as voxels with the plain mean.
TEST(LicUnits, EachSystemRefusesTheOthersPropertiesAndOldFilesLoadAsVoxels) {
    LicNetwork net;
    const auto vectors =
        makeVectorVolume({8, 8, 4}, [](glm::dvec3) { return glm::dvec3(1, 0, 0); });
    const auto noise = whiteNoiseVolume({8, 8, 4});
    const auto message = [&] {
        try {
            net.run(vectors, noise);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    net.lic->property("steps")->setJson(25, "t");
    EXPECT_EQ(message(),
              "processor 'lic' (LicVolume) failed: LicVolume: steps 25 apply to units "
              "'voxels'; with units 'world' set length and step (data units)");
    net.lic->property("steps")->resetToDefault();
    net.lic->property("length")->setJson(600.0, "t");
    net.lic->property("step")->setJson(0.5, "t");
    EXPECT_EQ(message(),
              "processor 'lic' (LicVolume) failed: LicVolume: length 600 in steps of "
              "at most 0.5 needs 1200 steps each way, more than 1000; use a longer "
              "step");
    net.lic->property("units")->setJson("voxels", "t");
    EXPECT_EQ(message(),
              "processor 'lic' (LicVolume) failed: LicVolume: length 600 apply to "
              "units 'world'; with units 'voxels' set steps and stepLength (vector "
              "voxels)");
    net.lic->property("length")->setJson(3.0, "t");
    net.lic->property("units")->setJson("world", "t");
    EXPECT_EQ(message(), "no error");
    EXPECT_EQ(net.lic->statistics()["stepsEachWay"], 6);

    LicVolume old("old");
    old.loaded(Json{{"stepLength", 0.5}, {"steps", 25}, {"kernel", "hann"}});
    EXPECT_EQ(old.property("units")->toJson(), "voxels");
    EXPECT_EQ(old.property("contrast")->toJson(), "none");
    LicVolume oldContrast("oldContrast");
    oldContrast.loaded(Json{{"steps", 25}, {"contrast", "normalize"}});
    EXPECT_EQ(oldContrast.property("contrast")->toJson(), "normalize");
    LicVolume fresh("fresh");
    fresh.loaded(Json{{"length", 12.0}});
    EXPECT_EQ(fresh.property("units")->toJson(), "world");
    EXPECT_EQ(fresh.property("contrast")->toJson(), "normalize");
}

// On the GPU, world units on two grids of the same field and box give the same LIC (the CPU
// version of this, with its reasoning, is in test_lic_world.cpp).
TEST(LicUnits, WorldUnitsGiveTheSameLicOnTwoGridsOnTheGpu) {
    const auto over = [](glm::ivec3 dims) {
        const glm::dvec3 spacing = glm::dvec3(16, 16, 4) / glm::dvec3(dims - 1);
        return makeVectorVolume(
            dims,
            [&](glm::dvec3 p) {
                const glm::dvec3 w = p * spacing;
                return glm::dvec3(-(w.y - 8), w.x - 8, 0.2);
            },
            spacing);
    };
    const auto noise = whiteNoiseVolume({17, 17, 5}, 4);
    LicParameters params;
    params.metric = LicMetric::World;
    params.stepLength = 0.5;
    params.steps = 8;
    LicNetwork coarseNet, fineNet;
    coarseNet.set(params);
    fineNet.set(params);
    const Volume& coarse = coarseNet.run(over({17, 17, 5}), noise);
    const Volume& fine = fineNet.run(over({33, 33, 3}), noise);
    double largest = 0;
    for (int y = 0; y < 17; ++y) {
        for (int x = 0; x < 17; ++x) {
            largest = std::max(largest,
                               std::abs(coarse.value(x, y, 4, 0) - fine.value(2 * x, 2 * y, 2, 0)));
        }
    }
    // Float positions on two grids round differently: the GPU-against-reference tolerance.
    EXPECT_LT(largest, kIntensityTolerance);
}

// Through the workspace format: a version-1 file from before units loads both processors as
// voxels (and the plain mean); a network in world units saved and loaded again stays in world
// units, whatever it changed (the loader's rule looks only at the voxel-only properties, which
// world units refuse to have changed).
TEST(LicUnits, WorkspacesKeepTheirUnitsThroughSavingAndLoading) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    const auto load = [&](const std::string& text) {
        auto network = std::make_unique<Network>();
        Workspace::loadFromString(*network, factory, text, "test.json", ".");
        return network;
    };
    const auto old = load(
        R"({"strata": 1, "processors": [)"
        R"({"id": "noise", "type": "NoiseVolume", "properties": {"dimensions": [128, 128, 128],)"
        R"( "points": 8000}},)"
        R"({"id": "lic", "type": "LicVolume", "properties": {"stepLength": 0.5, "steps": 25}}]})");
    EXPECT_EQ(old->find("noise")->property("units")->toJson(), "voxels");
    EXPECT_EQ(old->find("lic")->property("units")->toJson(), "voxels");
    EXPECT_EQ(old->find("lic")->property("contrast")->toJson(), "none");
    // Saved again, it says so and loads the same.
    const std::string saved = Workspace::toString(*old);
    EXPECT_EQ(Workspace::toString(*load(saved)), saved);

    Network world;
    auto& noise = world.emplace<NoiseVolume>("noise");
    auto& lic = world.emplace<LicVolume>("lic");
    noise.property("featureSize")->setJson(2.0, "t");
    lic.property("length")->setJson(15.0, "t");
    lic.property("contrastDeviation")->setJson(0.2, "t");
    const std::string worldSaved = Workspace::toString(world);
    const auto back = load(worldSaved);
    EXPECT_EQ(back->find("noise")->property("units")->toJson(), "world");
    EXPECT_EQ(back->find("lic")->property("units")->toJson(), "world");
    EXPECT_EQ(back->find("lic")->property("contrast")->toJson(), "normalize");
    EXPECT_EQ(Workspace::toString(*back), worldSaved);
}

}  // namespace
}  // namespace strata
