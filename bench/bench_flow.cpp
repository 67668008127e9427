// Flow benchmarks (issue 5). Every time is a median of repeated runs; ratios compare numbers
// measured in the same run.
//
//   strata_bench_flow [--only grid|fig5|cpu|iso] [--size N] [--repeats R] [--docs DIR]
//   [--keep-memory]
//                     [--steps 10,20]
//
//   grid: LicVolume over integrator x step length x streamline length on a solid-body rotation
//         (N^3, white noise N^3): GPU time per volume and the intensity error against the
//         exact-circle LIC and against a fine-RK4 reference; writes DIR/flow_lic_grid.md and
//         DIR/flow_lic_error_time.svg.
//   fig5: the paper's Fig. 5 (white against Halton noise) on the carotid flow, the LIC volume
//         ray cast: DIR/flow_fig5_white.png and DIR/flow_fig5_halton.png.
//   cpu:  LIC at N^3, RK4, 20 steps each way: the GLSL shader (on whatever GL the context
//         has; llvmpipe here) against the double-precision CPU reference.
//   iso:  IsoSurface against a direct vtkFlyingEdges3D call on the same volumes (--keep-memory:
//         glibc keeps freed memory, see runIso).

#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <malloc.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "../tests/gl/render_fixture.h"
#include "../tests/gl/volume_fixture.h"
#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "core/network.h"
#include "gl/context.h"
#include "io/vtk_volume_reader.h"
#include "processors/flow/lic_volume.h"
#include "processors/flow/noise_volume.h"
#include "processors/geometry/iso_surface.h"
#include "processors/output/image_writer.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "processors/sources/volume_source.h"
#include "processors/volume/volume_appearance.h"

namespace strata::bench {
namespace {

struct Options {
    std::string only;
    int size = 128;
    int repeats = 5;
    std::string docs = STRATA_SOURCE_DIR "/docs";
    bool keepMemory = false;
    std::vector<int> steps{10, 20};  // grid: streamline lengths
};

using Clock = std::chrono::steady_clock;

double since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

class VolumeKeep : public Processor {
public:
    explicit VolumeKeep(std::string id) : Processor(std::move(id)), input_("input") {
        addPort(input_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"VolumeKeep", "Volume Keep", "Bench", "Keeps a volume"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override { data = input_.getData(); }
    std::shared_ptr<const Volume> data;

private:
    VolumeInport input_;
};

// --- grid ---------------------------------------------------------------------------------

struct GridRow {
    std::string integrator;
    double step;
    int steps;
    double gpuMs;       // GL_TIME_ELAPSED around the dispatch
    double dispatchMs;  // wall clock from the dispatch to glFinish
    double rmsExact, maxExact;
    double rmsFine;
    double endPoint;  // mean end-point distance from the exact circle, voxels (CPU trace)
};

// LIC intensity at p from explicit sample positions (s = -L..L), box kernel.
double licFromPoints(const LicNoiseField& noise, const std::vector<glm::dvec3>& points,
                     double toUnit) {
    double sum = 0;
    for (const glm::dvec3& p : points)
        sum += noise.sample(p * toUnit);
    return sum / static_cast<double>(points.size());
}

void writeSvg(const std::string& path, const std::vector<GridRow>& rows) {
    // Log-log: x the dispatch time (the GPU timer reads 0 for compute on llvmpipe), y the RMS
    // error against the exact circles.
    double xMin = 1e300, xMax = 0, yMin = 1e300, yMax = 0;
    for (const GridRow& r : rows) {
        xMin = std::min(xMin, r.dispatchMs);
        xMax = std::max(xMax, r.dispatchMs);
        yMin = std::min(yMin, std::max(r.rmsExact, 1e-9));
        yMax = std::max(yMax, r.rmsExact);
    }
    const double lx0 = std::floor(std::log10(xMin)), lx1 = std::ceil(std::log10(xMax));
    const double ly0 = std::floor(std::log10(yMin)), ly1 = std::ceil(std::log10(yMax));
    const double w = 720, h = 480, left = 80, right = 170, top = 30, bottom = 60;
    const auto X = [&](double v) {
        return left + (std::log10(v) - lx0) / (lx1 - lx0) * (w - left - right);
    };
    const auto Y = [&](double v) {
        return top + (ly1 - std::log10(std::max(v, 1e-9))) / (ly1 - ly0) * (h - top - bottom);
    };
    std::ostringstream s;
    s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
      << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
         "fill='white'/>\n";
    for (double e = lx0; e <= lx1; ++e) {
        s << "<line x1='" << X(std::pow(10, e)) << "' y1='" << top << "' x2='" << X(std::pow(10, e))
          << "' y2='" << h - bottom << "' stroke='#ddd'/><text x='" << X(std::pow(10, e)) << "' y='"
          << h - bottom + 18 << "' text-anchor='middle'>1e" << e << "</text>\n";
    }
    for (double e = ly0; e <= ly1; ++e) {
        s << "<line x1='" << left << "' y1='" << Y(std::pow(10, e)) << "' x2='" << w - right
          << "' y2='" << Y(std::pow(10, e)) << "' stroke='#ddd'/><text x='" << left - 8 << "' y='"
          << Y(std::pow(10, e)) + 4 << "' text-anchor='end'>1e" << e << "</text>\n";
    }
    s << "<text x='" << (left + w - right) / 2 << "' y='" << h - 15
      << "' text-anchor='middle'>time per volume, dispatch to glFinish (ms, log)</text>\n";
    s << "<text x='20' y='" << (top + h - bottom) / 2 << "' transform='rotate(-90 20 "
      << (top + h - bottom) / 2
      << ")' text-anchor='middle'>RMS intensity error vs exact circles (log)</text>\n";
    for (const char* integrator : {"euler", "rk4"}) {
        const char* color = std::string(integrator) == "rk4" ? "#c0392b" : "#2e6fba";
        for (const GridRow& r : rows) {
            if (r.integrator != integrator)
                continue;
            const double x = X(r.dispatchMs), y = Y(r.rmsExact);
            if (r.integrator == "rk4") {
                s << "<rect x='" << x - 4 << "' y='" << y - 4 << "' width='8' height='8' fill='"
                  << color << "'/>";
            } else {
                s << "<circle cx='" << x << "' cy='" << y << "' r='4.5' fill='" << color << "'/>";
            }
            s << "<text x='" << x + 7 << "' y='" << y - 5 << "' font-size='9' fill='" << color
              << "'>h" << r.step << " L" << r.steps << "</text>\n";
        }
    }
    s << "<circle cx='" << w - right + 20 << "' cy='" << top + 10
      << "' r='4.5' fill='#2e6fba'/><text x='" << w - right + 30 << "' y='" << top + 14
      << "'>Euler</text>\n";
    s << "<rect x='" << w - right + 16 << "' y='" << top + 26
      << "' width='8' height='8' fill='#c0392b'/><text x='" << w - right + 30 << "' y='" << top + 34
      << "'>RK4</text>\n";
    s << "<text x='" << w - right + 16 << "' y='" << top + 60
      << "' font-size='10'>h: step (voxels)</text>\n";
    s << "<text x='" << w - right + 16 << "' y='" << top + 74
      << "' font-size='10'>L: steps each way</text>\n";
    s << "</svg>\n";
    std::ofstream(path) << s.str();
}

void runGrid(const Options& o) {
    const int n = o.size;
    const double c = 0.5 * (n - 1);
    const auto vectors = test::makeFieldVolume({n, n, n}, 3, [&](glm::ivec3 p, float* v) {
        v[0] = static_cast<float>(-(p.y - c));
        v[1] = static_cast<float>(p.x - c);
        v[2] = 0.0f;
    });
    const NoiseGrid grid = whiteNoise({n, n, n}, 2017);
    const auto noise = test::makeFieldVolume(
        {n, n, n}, 1, [&](glm::ivec3 p, float* v) { *v = grid.values[grid.index(p.x, p.y, p.z)]; });
    const LicNoiseField noiseField(*noise);
    const VectorField field(*vectors);
    const double toUnit = 1.0 / (n - 1);

    // Error samples: voxels whose circle stays inside the box and away from the axis.
    SplitMix64 rng(5);
    std::vector<glm::ivec3> samples;
    while (samples.size() < 2000) {
        const glm::ivec3 p(int(rng.below(std::uint64_t(n))), int(rng.below(std::uint64_t(n))),
                           int(rng.below(std::uint64_t(n))));
        const double r = glm::length(glm::dvec2(p.x - c, p.y - c));
        if (r >= 2.0 && r <= c - 2.0)
            samples.push_back(p);
    }

    // One LicVolume per integrator, so that switching configurations never rebuilds a shader
    // (llvmpipe compiles a program at its first dispatch, which would land in the timing).
    Network network;
    auto& v = network.emplace<test::VolumeInput>("vectors");
    auto& nz = network.emplace<test::VolumeInput>("noise");
    v.set(vectors);
    nz.set(noise);
    struct Variant {
        const char* integrator;
        LicVolume* lic;
        VolumeKeep* keep;
    };
    std::vector<Variant> variants;
    for (const char* integrator : {"euler", "rk4"}) {
        auto& lic = network.emplace<LicVolume>(std::string("lic_") + integrator);
        auto& keep = network.emplace<VolumeKeep>(std::string("keep_") + integrator);
        network.connect("vectors.volume", lic.identifier() + ".vectors");
        network.connect("noise.volume", lic.identifier() + ".noise");
        network.connect(lic.identifier() + ".volume", keep.identifier() + ".input");
        lic.property("integrator")->setJson(integrator, "bench");
        // Steps in vector voxels and the plain mean: what the reference computes.
        lic.property("units")->setJson("voxels", "bench");
        lic.property("contrast")->setJson("none", "bench");
        variants.push_back({integrator, &lic, &keep});
    }
    const ExecutionPlan plan = network.compile();
    plan.run();  // uploads and compiles both variants

    struct Config {
        const Variant* variant;
        double h;
        int steps;
        std::vector<double> gpu, dispatch;
    };
    std::vector<Config> configs;
    for (const Variant& variant : variants) {
        for (double h : {1.0, 0.5, 0.25}) {
            for (int steps : o.steps)
                configs.push_back({&variant, h, steps, {}, {}});
        }
    }
    const auto runConfig = [&](Config& config) {
        LicVolume& lic = *config.variant->lic;
        lic.property("stepLength")->setJson(config.h, "bench");
        lic.property("steps")->setJson(config.steps, "bench");
        lic.invalidate(InvalidationLevel::Output);
        plan.run();
    };
    // Round robin over the configurations, so that the load of a shared machine spreads over
    // all of them instead of landing on a few.
    for (int r = 0; r < o.repeats; ++r) {
        for (Config& config : configs) {
            runConfig(config);
            config.gpu.push_back(
                config.variant->lic->statistics()["gpuMilliseconds"].get<double>());
            config.dispatch.push_back(
                config.variant->lic->statistics()["dispatchMilliseconds"].get<double>());
            std::printf("pass %d %s h=%g L=%d: %.0f ms\n", r, config.variant->integrator, config.h,
                        config.steps, config.dispatch.back());
            std::fflush(stdout);
        }
    }

    std::vector<GridRow> rows;
    for (Config& config : configs) {
        runConfig(config);  // the output to measure the error of
        const Volume& out = *config.variant->keep->data;
        const double h = config.h;
        const int steps = config.steps;
        const std::string integrator = config.variant->integrator;
        LicParameters params;
        params.integrator = integrator == "rk4" ? LicIntegrator::Rk4 : LicIntegrator::Euler;
        params.stepLength = h;
        params.steps = steps;
        LicParameters fine = params;
        fine.integrator = LicIntegrator::Rk4;
        fine.stepLength = h / 8;
        fine.steps = steps * 8;
        double sumExact = 0, maxExact = 0, sumFine = 0, sumEnd = 0;
        for (const glm::ivec3& s : samples) {
            const glm::dvec3 p(s);
            const double r = glm::length(glm::dvec2(p.x - c, p.y - c));
            const double phi = std::atan2(p.y - c, p.x - c);
            std::vector<glm::dvec3> exact;
            for (int k = -steps; k <= steps; ++k) {
                const double a = phi + k * h / r;  // unit speed: angle = arc / r
                exact.emplace_back(c + r * std::cos(a), c + r * std::sin(a), p.z);
            }
            std::vector<glm::dvec3> reference{p};
            for (int sign : {1, -1}) {
                const LicTrace t = licTrace(field, fine, p, sign);
                for (std::size_t i = 7; i < t.points.size(); i += 8)
                    reference.push_back(t.points[i]);
            }
            const LicTrace forward = licTrace(field, params, p, 1);
            sumEnd += glm::length(forward.points.back() - exact.back());
            const double gpuValue = out.value(s.x, s.y, s.z, 0);
            const double e = gpuValue - licFromPoints(noiseField, exact, toUnit);
            const double f = gpuValue - licFromPoints(noiseField, reference, toUnit);
            sumExact += e * e;
            maxExact = std::max(maxExact, std::abs(e));
            sumFine += f * f;
        }
        const double count = static_cast<double>(samples.size());
        rows.push_back({integrator, h, steps, median(config.gpu), median(config.dispatch),
                        std::sqrt(sumExact / count), maxExact, std::sqrt(sumFine / count),
                        sumEnd / count});
        const GridRow& row = rows.back();
        std::printf(
            "%-5s h=%-4g L=%-3d  timer %.1f ms  dispatch %.1f ms  rms(exact) %.3g  max(exact) %.3g "
            " rms(fine) %.3g  end %.3g\n",
            integrator.c_str(), h, steps, row.gpuMs, row.dispatchMs, row.rmsExact, row.maxExact,
            row.rmsFine, row.endPoint);
    }
    std::ostringstream md;
    md << "| integrator | step (voxels) | steps each way | ms per " << n
       << "^3, dispatch to glFinish | GPU timer ms"
       << " | RMS error vs exact | max error vs exact | RMS error vs fine RK4 | end-point error "
          "(voxels) |\n"
       << "|---|---|---|---|---|---|---|---|---|\n";
    char line[256];
    for (const GridRow& r : rows) {
        std::snprintf(line, sizeof line,
                      "| %s | %g | %d | %.0f | %.1f | %.2e | %.2e | %.2e | %.2e |\n",
                      r.integrator.c_str(), r.step, r.steps, r.dispatchMs, r.gpuMs, r.rmsExact,
                      r.maxExact, r.rmsFine, r.endPoint);
        md << line;
    }
    md << "\nTimes are medians of " << o.repeats << " runs; errors over " << samples.size()
       << " random voxels at radius 2 to " << c - 2 << " from the axis (white noise " << n
       << "^3, intensities in [0, 1]).\n";
    md << "\nGL renderer: " << gl::Context::shared().info().renderer << "\n";
    std::ofstream(o.docs + "/flow_lic_grid.md") << md.str();
    writeSvg(o.docs + "/flow_lic_error_time.svg", rows);
    std::printf("%s", md.str().c_str());
}

// --- fig5 ---------------------------------------------------------------------------------

void runFig5(const Options& o) {
    // The LIC volume ray cast on its own (HybridCompositor's volumes inport), as in the paper's
    // Fig. 5. Each noise gets the same transfer function relative to its own LIC intensities
    // inside the flow (the two differ by a factor of ten in level): transparent up to the median,
    // opaque towards the 99th percentile.
    for (const char* type : {"white", "halton"}) {
        Network network;
        network.searchPath().setWorkspaceDirectory(STRATA_SOURCE_DIR "/data");
        auto& flow = network.emplace<VolumeSource>("flow");
        auto& noise = network.emplace<NoiseVolume>("noise");
        auto& lic = network.emplace<LicVolume>("lic");
        auto& look = network.emplace<VolumeAppearance>("look");
        auto& collect = network.emplace<FragmentCollector>("collect");
        auto& compose = network.emplace<HybridCompositor>("compose");
        auto& writer = network.emplace<ImageWriter>(std::string("flow_fig5_") + type);
        auto& keep = network.emplace<VolumeKeep>("keep");
        const std::string writerInput = writer.identifier() + ".image";
        const std::vector<std::pair<std::string, std::string>> connections = {
            {"flow.volume", "lic.vectors"},     {"noise.volume", "lic.noise"},
            {"lic.volume", "keep.input"},       {"lic.volume", "look.input"},
            {"look.output", "compose.volumes"}, {"collect.fragments", "compose.fragments"},
            {"compose.image", writerInput}};
        for (const auto& [from, to] : connections)
            network.connect(from, to);
        const auto set = [](Processor& p, const char* name, const Json& value) {
            p.property(name)->setJson(value, name);
        };
        set(flow, "file", "carotid.vtk");
        set(flow, "field", "vectors");
        set(noise, "type", type);
        set(noise, "units", "voxels");
        set(noise, "dimensions", Json::array({128, 128, 128}));
        set(noise, "points", 8000);
        set(noise, "splatRadius", 1.5);
        set(lic, "scale", 2.0);
        set(lic, "units", "voxels");
        set(lic, "contrast", "none");
        set(lic, "steps", 25);
        set(lic, "stepLength", 0.5);
        set(lic, "kernel", "hann");
        set(lic, "minSpeed", 0.5);
        set(look, "scalar", "x");
        set(look, "shading", true);  // gradient shading gives the streaks their 3D form
        set(collect, "size", Json::array({640, 480}));
        set(collect, "camera",
            Json{{"projection", "perspective"},
                 {"from", {206.5, -4.0, 88.25}},
                 {"to", {137.5, 104.0, 23.0}},
                 {"up", {0.0, 0.0, 1.0}},
                 {"fovY", 30.0},
                 {"near", 1.0},
                 {"far", 2000.0}});
        set(compose, "background", Json::array({0.0, 0.0, 0.0, 1.0}));
        network.outputPlaces().setDirectory(o.docs);

        network.compile({"keep"}).run();
        const Volume& licVolume = *keep.data;
        std::vector<double> intensities;
        for (int z = 0; z < licVolume.dimensions.z; ++z) {
            for (int y = 0; y < licVolume.dimensions.y; ++y) {
                for (int x = 0; x < licVolume.dimensions.x; ++x) {
                    if (licVolume.value(x, y, z, 1) > 0.5)
                        intensities.push_back(licVolume.value(x, y, z, 0));
                }
            }
        }
        std::sort(intensities.begin(), intensities.end());
        const auto at = [&](double q) {
            return intensities[static_cast<std::size_t>(q * double(intensities.size() - 1))];
        };
        const double q50 = at(0.5), q80 = at(0.8), q95 = at(0.95), q99 = at(0.99);
        set(look, "transferFunction",
            Json{{"range", {0.0, q99 * 1.2}},
                 {"points",
                  {{0.0, 1.0, 1.0, 1.0, 0.0},
                   {q50, 0.9, 0.85, 0.7, 0.0},
                   {q80, 0.95, 0.9, 0.75, 0.05},
                   {q95, 1.0, 0.95, 0.85, 0.3},
                   {q99, 1.0, 1.0, 0.95, 0.7}}}});
        const auto start = Clock::now();
        network.compile().run();
        std::printf(
            "%s noise: LIC intensity in the flow (%zu voxels): median %.4f, 80 %% %.4f, 95 %% "
            "%.4f, "
            "99 %% %.4f; LIC %.0f ms; render %.0f ms -> %s\n",
            type, intensities.size(), q50, q80, q95, q99,
            lic.statistics()["milliseconds"].get<double>(), since(start),
            writer.outputPath().c_str());
    }
}

// --- cpu ----------------------------------------------------------------------------------

void runCpu(const Options& o) {
    const int n = o.size;
    const double c = 0.5 * (n - 1);
    // A helical flow with varying speed (rotation plus an axial component).
    const auto vectors = test::makeFieldVolume({n, n, n}, 3, [&](glm::ivec3 p, float* v) {
        v[0] = static_cast<float>(-(p.y - c));
        v[1] = static_cast<float>(p.x - c);
        v[2] = static_cast<float>(0.3 * c * std::sin(p.x * 0.05));
    });
    const NoiseGrid grid = haltonNoise({n, n, n}, 20000, 1.5, 1);
    const auto noise = test::makeFieldVolume(
        {n, n, n}, 1, [&](glm::ivec3 p, float* v) { *v = grid.values[grid.index(p.x, p.y, p.z)]; });
    LicParameters params;
    params.integrator = LicIntegrator::Rk4;
    params.steps = 20;
    params.stepLength = 0.5;

    Network network;
    auto& v = network.emplace<test::VolumeInput>("vectors");
    auto& nz = network.emplace<test::VolumeInput>("noise");
    auto& lic = network.emplace<LicVolume>("lic");
    auto& keep = network.emplace<VolumeKeep>("keep");
    network.connect("vectors.volume", "lic.vectors");
    network.connect("noise.volume", "lic.noise");
    network.connect("lic.volume", "keep.input");
    // The reference's parameters: 20 steps of 0.5 vector voxels, box kernel, the plain mean.
    lic.property("units")->setJson("voxels", "bench");
    lic.property("contrast")->setJson("none", "bench");
    v.set(vectors);
    nz.set(noise);
    const ExecutionPlan plan = network.compile();
    std::vector<double> gpu, dispatch, gpuWall, cpu;
    for (int r = -1; r < o.repeats; ++r) {  // one untimed run: llvmpipe compiles at first use
        lic.invalidate(InvalidationLevel::Output);
        const auto start = Clock::now();
        plan.run();
        if (r < 0)
            continue;
        gpuWall.push_back(since(start));
        gpu.push_back(lic.statistics()["gpuMilliseconds"].get<double>());
        dispatch.push_back(lic.statistics()["dispatchMilliseconds"].get<double>());
    }
    std::shared_ptr<Volume> reference;
    for (int r = 0; r < o.repeats; ++r) {
        const auto start = Clock::now();
        reference = licVolumeReference(*vectors, *noise, params, vectors->dimensions);
        cpu.push_back(since(start));
    }
    double maxDiff = 0;
    for (int z = 0; z < n; ++z) {
        for (int y = 0; y < n; ++y) {
            for (int x = 0; x < n; ++x)
                maxDiff = std::max(
                    maxDiff, std::abs(keep.data->value(x, y, z, 0) - reference->value(x, y, z, 0)));
        }
    }
    std::printf("| LIC %d^3, RK4, h 0.5, 20 steps each way | median of %d |\n|---|---|\n", n,
                o.repeats);
    std::printf("| GLSL compute (%s), dispatch to glFinish | %.0f ms |\n",
                gl::Context::shared().info().renderer.c_str(), median(dispatch));
    std::printf("| GLSL compute, GPU timer (GL_TIME_ELAPSED) | %.1f ms |\n", median(gpu));
    std::printf(
        "| GLSL compute, whole LicVolume run (field scaling, uploads, download) | %.0f ms |\n",
        median(gpuWall));
    std::printf("| CPU reference (double, one thread) | %.0f ms |\n", median(cpu));
    std::printf(
        "| ratio CPU reference / GLSL dispatch | %.2f |\n| ratio CPU reference / whole LicVolume "
        "run | %.2f |\n",
        median(cpu) / median(dispatch), median(cpu) / median(gpuWall));
    std::printf("| max intensity difference GPU vs CPU | %.2e |\n", maxDiff);
}

// --- iso ----------------------------------------------------------------------------------

struct IsoCase {
    std::string name;
    std::shared_ptr<const Volume> volume;
    double iso;
};

void runIso(const Options& o) {
    if (o.keepMemory) {
        // Page faults cost about 15 us each in this VM (measured with perf: the fault path
        // dominates both sides), so whichever side happens to get fresh pages from the OS
        // loses. With the allocator keeping freed memory, both reuse pages and the ratio
        // measures the work.
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
        mallopt(M_TRIM_THRESHOLD, 1 << 30);
    }
    std::printf("allocator: %s\n",
                o.keepMemory ? "keeps freed memory (mallopt)" : "glibc defaults");
    std::vector<IsoCase> cases;
    cases.push_back({"carotid scalars 76x49x45, iso 200",
                     readVtkVolume(STRATA_SOURCE_DIR "/data/carotid.vtk", "scalars"), 200.0});
    const int n = o.size;
    // A gyroid: surface everywhere, the worst case for the per-vertex conversion.
    const double k = 2 * std::numbers::pi / 32;
    const auto gyroid = test::makeFieldVolume({n, n, n}, 1, [&](glm::ivec3 p, float* v) {
        *v = static_cast<float>(std::sin(k * p.x) * std::cos(k * p.y) +
                                std::sin(k * p.y) * std::cos(k * p.z) +
                                std::sin(k * p.z) * std::cos(k * p.x));
    });
    // Iso 0.3 cuts only edges; iso 0 also hits the many samples where the gyroid is exactly
    // 0, where vertices are welded.
    cases.push_back({"gyroid " + std::to_string(n) + "^3, iso 0.3", gyroid, 0.3});
    cases.push_back({"gyroid " + std::to_string(n) + "^3, iso 0 (exact grid values)", gyroid, 0.0});
    const double cc = 0.5 * (n - 1);
    cases.push_back(
        {"sphere " + std::to_string(n) + "^3, r = " + std::to_string(n / 3),
         test::makeFieldVolume({n, n, n}, 1,
                               [&](glm::ivec3 p, float* v) {
                                   *v = static_cast<float>(glm::length(
                                       glm::dvec3(p) - glm::dvec3(cc + 0.1, cc - 0.2, cc + 0.3)));
                               }),
         n / 3.0});
    std::printf(
        "| volume | triangles | vtkFlyingEdges3D direct (ms) | IsoSurface::process (ms) | ratio "
        "|\n|---|---|---|---|---|\n");
    for (const IsoCase& c : cases) {
        // Direct: the image data prepared outside the timing, as a VTK user would hold it.
        auto image = vtkSmartPointer<vtkImageData>::New();
        image->SetDimensions(c.volume->dimensions.x, c.volume->dimensions.y,
                             c.volume->dimensions.z);
        auto array = vtkSmartPointer<vtkFloatArray>::New();
        array->SetNumberOfTuples(static_cast<vtkIdType>(c.volume->voxelCount()));
        for (int z = 0, i = 0; z < c.volume->dimensions.z; ++z) {
            for (int y = 0; y < c.volume->dimensions.y; ++y) {
                for (int x = 0; x < c.volume->dimensions.x; ++x, ++i)
                    array->SetValue(i, float(c.volume->value(x, y, z)));
            }
        }
        image->GetPointData()->SetScalars(array);

        Network network;
        auto& feed = network.emplace<test::VolumeInput>("v");
        auto& iso = network.emplace<IsoSurface>("iso");
        network.connect("v.volume", "iso.volume");
        feed.set(c.volume);
        iso.property("isoValue")->setJson(c.iso, "bench");
        network.compile({"iso"}).run();  // puts the volume on the feed's outport
        std::vector<double> direct, processor;
        vtkIdType triangles = 0;
        // Interleaved, so both see the same machine load; one warm-up each. Each timing
        // includes freeing the previous result (the processor frees its previous mesh when it
        // sets the new one).
        vtkSmartPointer<vtkFlyingEdges3D> previous;
        for (int r = -1; r < o.repeats; ++r) {
            auto start = Clock::now();
            previous = nullptr;
            auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
            fe->SetInputData(image);
            fe->SetValue(0, c.iso);
            fe->SetComputeNormals(true);
            fe->SetComputeGradients(false);
            fe->SetComputeScalars(false);
            fe->Update();
            triangles = fe->GetOutput()->GetNumberOfPolys();
            previous = fe;
            const double d = since(start);
            start = Clock::now();
            iso.process();
            const double p = since(start);
            if (r >= 0) {
                direct.push_back(d);
                processor.push_back(p);
            }
        }
        std::printf("| %s | %lld | %.2f | %.2f | %.3f |\n", c.name.c_str(),
                    static_cast<long long>(triangles), median(direct), median(processor),
                    median(processor) / median(direct));
    }
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata::bench;
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "strata_bench_flow: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--only")
            o.only = next();
        else if (a == "--size")
            o.size = std::stoi(next());
        else if (a == "--repeats")
            o.repeats = std::stoi(next());
        else if (a == "--docs")
            o.docs = next();
        else if (a == "--keep-memory")
            o.keepMemory = true;
        else if (a == "--steps") {
            o.steps.clear();
            std::stringstream list(next());
            for (std::string item; std::getline(list, item, ',');)
                o.steps.push_back(std::stoi(item));
        } else {
            std::fprintf(stderr,
                         "strata_bench_flow: unknown argument '%s' (--only grid|fig5|cpu|iso, "
                         "--size N, --repeats R, --docs DIR, --keep-memory, --steps 10,20)\n",
                         a.c_str());
            return 2;
        }
    }
    try {
        strata::gl::Context::shared();
        std::printf("GL renderer: %s\n", strata::gl::Context::shared().info().renderer.c_str());
        if (o.only.empty() || o.only == "iso")
            runIso(o);
        if (o.only.empty() || o.only == "cpu")
            runCpu(o);
        if (o.only.empty() || o.only == "grid")
            runGrid(o);
        if (o.only.empty() || o.only == "fig5")
            runFig5(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_flow: %s\n", e.what());
        return 1;
    }
    return 0;
}
