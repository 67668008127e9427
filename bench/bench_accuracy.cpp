// Accuracy against time for every knob that trades one for the other (docs/accuracy.md), in one
// run. Per knob: the error against an exact answer (a closed form, the double-precision
// reference compositor or sum, or the same frame without the approximation) and the median time
// of repeated runs, as a Markdown table on stdout and a plot DIR/accuracy_<knob>.svg and .png.
//
//   strata_bench_accuracy [--frames N] [--size S] [--docs DIR] [--only KNOB,...] [--data DIR]
//
//   sampling  samplingRate x step splitting x jitter on the analytic scene of
//             strata_bench_volume --only accuracy (a ramp slab between quads, a tilted quad
//             inside it; closed form per pixel)
//   lic       LicVolume integrator x step length at a fixed streamline length (8 voxels) on a
//             solid-body rotation, whose streamlines are exact circles: against the LIC of the
//             same samples on the exact circle, and against the continuous line integral
//   sort      HybridCompositor sort off / insertion / shell / default on N tilted quads drawn in
//             random depth order: against the double-precision reference compositor
//   pages     FragmentCollector layouts and page sizes on quads of random extent: against the
//             reference compositor (the layouts are exact: the error is float rounding)
//   efd       early fragment discarding (discardMargin) while the camera orbits nested
//             spheres: against the frame from the same camera with discarding off
//   overflow  per-pixel limits (layered maxDepth, resolve maxFragments) x overflow policy
//             (nearest, mark): against the unbounded reference
//   antialias FragmentCollector samples 1, 4, 9, 16 (and 64 once) on the protein of
//             workspaces/protein.json (1CA2: opaque licorice, ribbons at 60 %, its camera):
//             against the 16-samples image, the reference; 64 against 16 says how far that
//             reference is from converged
//   cutoff    ChargeVolume cutoff x grid spacing on data/hca-bind_hca.pqr, with and without
//             screening: against the exact double sum at random voxels and, interpolated
//             trilinearly as a ray caster samples the grid, at random points
//
// Times are medians of N runs after warm-up runs (shader compiles, buffer growth), from the
// processors' GPU timer queries (statistics()["gpuMilliseconds"]); LicVolume's timer reads 0
// for compute dispatches on llvmpipe, so its rows use the wall clock from the dispatch to
// glFinish (dispatchMilliseconds).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../tests/gl/volume_fixture.h"
#include "algorithm/electrostatics.h"
#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "algorithm/primitives.h"
#include "algorithm/reference_compositor.h"
#include "algorithm/ribbon.h"
#include "core/processor_factory.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "io/pdb_reader.h"
#include "plot.h"
#include "ports/molecule_port.h"
#include "processors/flow/lic_volume.h"
#include "processors/molecule/charge_volume.h"
#include "processors/molecule/licorice_mesh.h"
#include "processors/molecule/molecule_source.h"
#include "ramp_scene.h"

namespace strata::bench {
namespace {

struct Options {
    int frames = 5;
    int size = 192;
    std::string docs = "docs";
    std::string data = STRATA_BENCH_DATA_DIR;
    std::set<std::string> only;  // empty: every knob
    bool wants(const std::string& knob) const { return only.empty() || only.count(knob) > 0; }
};

const std::vector<std::string> kKnobs = {"sampling", "lic",      "sort",   "pages",
                                         "efd",      "overflow", "cutoff", "antialias"};

// RMSE and maximum of differences.
class ErrorStats {
public:
    void add(double d) {
        sum_ += d * d;
        max_ = std::max(max_, std::abs(d));
        ++count_;
    }
    double rmse() const { return count_ ? std::sqrt(sum_ / double(count_)) : 0.0; }
    double max() const { return max_; }

private:
    double sum_ = 0, max_ = 0;
    std::size_t count_ = 0;
};

// RGB of `image` against premultiplied reference colours, one per pixel (image rows).
ErrorStats imageError(const Image& image, const std::vector<glm::dvec4>& exact) {
    ErrorStats e;
    for (std::size_t i = 0; i < exact.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            e.add(double(image.color[i][k]) - exact[i][k]);
    }
    return e;
}

// RGB of `image` against `exact`, added to `e` (so that several frames pool into one RMSE).
ErrorStats imageError(const Image& image, const Image& exact, ErrorStats e) {
    for (std::size_t i = 0; i < exact.color.size(); ++i) {
        for (int k = 0; k < 3; ++k)
            e.add(double(image.color[i][k]) - double(exact.color[i][k]));
    }
    return e;
}

std::string num(double v, const char* format = "%.3g") {
    char s[64];
    std::snprintf(s, sizeof s, format, v);
    return s;
}

// The points of one knob's plot (error against time), grouped into series by name.
class Plot {
public:
    void add(const std::string& series, double ms, double error) {
        auto it = std::find_if(series_.begin(), series_.end(),
                               [&](const Series& s) { return s.name == series; });
        if (it == series_.end()) {
            series_.push_back({series, {}, {}});
            it = series_.end() - 1;
        }
        it->x.push_back(ms);
        it->y.push_back(error);
    }
    void write(const Options& o, const std::string& knob, const std::string& title,
               const std::string& xLabel, const std::string& yLabel, bool logY = true) const {
        const std::string base = o.docs + "/accuracy_" + knob;
        writePlots(base, series_, {title, xLabel, yLabel, true, logY});
        std::printf("\nplot: %s.png, %s.svg\n", base.c_str(), base.c_str());
    }

private:
    std::vector<Series> series_;
};

const glm::dvec4 kBackground(0.05, 0.1, 0.15, 1.0);  // straight; alpha 1, so premultiplied too

// meshes and volumes -> FragmentCollector -> HybridCompositor -> capture, frame after frame.
// The compositor composites exactly (terminationOpacity 1) unless a knob sets otherwise.
class Pipeline {
public:
    Pipeline(int meshes, int volumes) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        capture_ = &network_.emplace<test::ImageCapture>("capture");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        for (int i = 0; i < meshes; ++i) {
            auto& m = network_.emplace<test::MeshInput>("m" + std::to_string(i));
            network_.connect(m.outport("mesh")->path(), "collect.meshes");
            m.set(test::quadAt(0.0, glm::dvec3(0.0), 0.0));
            meshes_.push_back(&m);
        }
        for (int i = 0; i < volumes; ++i) {
            auto& v = network_.emplace<test::VolumeInput>("v" + std::to_string(i));
            network_.connect(v.outport("volume")->path(), "compose.volumes");
            volumes_.push_back(&v);
        }
        set(*compose_, "terminationOpacity", 1.0);
        set(*compose_, "background",
            Json::array({kBackground.r, kBackground.g, kBackground.b, kBackground.a}));
    }

    static void set(Processor& p, const char* name, const Json& value) {
        p.property(name)->setJson(value, name);
    }
    void setMesh(int i, std::shared_ptr<const Mesh> m) {
        meshes_[std::size_t(i)]->set(std::move(m));
    }
    void setVolume(int i, std::shared_ptr<const Volume> v) {
        volumes_[std::size_t(i)]->set(std::move(v));
    }
    void setCamera(const Camera& camera, glm::ivec2 size) {
        collect_->camera().set(camera);
        collect_->size().set(size);
    }
    FragmentCollector& collect() { return *collect_; }
    HybridCompositor& compose() { return *compose_; }
    const Image& image() const { return *capture_->image; }

    struct Frame {
        double capture = 0, resolve = 0;  // GPU ms: every pass the collector timed; the resolve
        Json collector, compositor;
    };
    // One frame, captured again even where nothing changed.
    Frame run() {
        collect_->invalidate(InvalidationLevel::Output);
        network_.compile().run();
        Frame f;
        f.collector = collect_->statistics();
        f.compositor = compose_->statistics();
        f.capture = totalGpuMilliseconds(f.collector);
        f.resolve = f.compositor["gpuMilliseconds"].value("resolve", 0.0);
        return f;
    }

    struct Measured {
        double capture = 0, resolve = 0, frame = 0;  // medians
        Json collector, compositor;                  // of the last frame
    };
    // Two warm-up frames, then `frames` measured ones; image() is the last frame's.
    Measured measure(int frames) {
        std::vector<double> capture, resolve, total;
        Measured m;
        for (int f = -2; f < frames; ++f) {
            const Frame frame = run();
            if (f < 0)
                continue;
            capture.push_back(frame.capture);
            resolve.push_back(frame.resolve);
            total.push_back(frame.capture + frame.resolve);
            m.collector = frame.collector;
            m.compositor = frame.compositor;
        }
        m.capture = median(capture);
        m.resolve = median(resolve);
        m.frame = median(total);
        return m;
    }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    test::ImageCapture* capture_;
    std::vector<test::MeshInput*> meshes_;
    std::vector<test::VolumeInput*> volumes_;
};

// ---- sampling: the closed-form ramp slab ------------------------------------------------

std::vector<glm::dvec4> rampExact(const Ramp& ramp, const Camera& camera, glm::ivec2 size) {
    const double facing = 1.0 / std::sqrt(1.0 + 0.36 + 0.09);
    const glm::dvec4 tilted = test::storedFragment(kTilted, 0.45, facing);
    std::vector<glm::dvec4> exact;
    for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
            const test::Ray ray = test::pixelRay(camera, size, x, y);
            const double tf = 10.0 - (0.6 * ray.origin.x + 0.3 * ray.origin.y);
            const double d1 = ramp.depthTo(tf), d = ramp.depthTo(14.0);
            // Constant colour: each part of the slab acts as a homogeneous medium with its
            // optical depth.
            exact.push_back(test::exactComposite({{6.0, tf, d1 / (tf - 6.0), ramp.color},
                                                  {tf, 14.0, (d - d1) / (14.0 - tf), ramp.color}},
                                                 {{5.0, test::storedFragment(kFront, 0.35)},
                                                  {tf, tilted},
                                                  {15.0, test::storedFragment(kBack, 0.6)}},
                                                 kBackground));
        }
    }
    return exact;
}

void sampling(const Options& o) {
    Pipeline p(3, 1);
    const glm::ivec2 size(o.size);
    const Camera camera = test::orthoCamera();
    p.setCamera(camera, size);
    p.setMesh(0, test::quadAt(5.0, kFront, 0.35));
    p.setMesh(1, test::quadAt(-5.0, kBack, 0.6));
    p.setMesh(2, tiltedQuad());
    const Ramp ramp;
    const std::vector<glm::dvec4> exact = rampExact(ramp, camera, size);

    std::printf("\n### sampling: ray sampling rate (%dx%d, ramp slab, closed form)\n\n", size.x,
                size.y);
    std::printf(
        "| step splitting | jitter | samples per voxel | steps per ray | resolve ms | frame ms | "
        "RMSE | max error |\n|---|---|---|---|---|---|---|---|\n");
    Plot plot;
    struct Variant {
        bool split, jitter;
        const char* name;
    };
    for (const Variant v : {Variant{true, false, "split"}, Variant{true, true, "split + jitter"},
                            Variant{false, false, "no split"}}) {
        Pipeline::set(p.compose(), "stepSplitting", v.split);
        Pipeline::set(p.compose(), "jitter", v.jitter);
        for (double rate : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) {
            p.setVolume(0, ramp.volume(rate));
            const auto m = p.measure(o.frames);
            const ErrorStats e = imageError(p.image(), exact);
            const double steps = m.compositor["volumeSamples"].get<double>() /
                                 m.compositor["volumeRays"].get<double>();
            std::printf("| %s | %s | %g | %.1f | %.1f | %.1f | %.3g | %.3g |\n",
                        v.split ? "on" : "off", v.jitter ? "on" : "off", rate, steps, m.resolve,
                        m.frame, e.rmse(), e.max());
            std::fflush(stdout);
            plot.add(v.name, m.resolve, e.rmse());
        }
    }
    plot.write(o, "sampling", "Ray sampling: RMSE against the closed form vs resolve time",
               "resolve GPU ms (median)", "RMSE (RGB)");
}

// ---- lic: integrator x step on exact circles --------------------------------------------

void lic(const Options& o) {
    constexpr int kSize = 48;
    constexpr double kArc = 8.0;  // streamline length each way, voxels
    const double c = 0.5 * (kSize - 1);
    const glm::ivec3 dims(kSize);
    // Solid-body rotation: a linear field, so trilinear interpolation is exact and every
    // streamline is a circle about the z axis through the centre.
    const auto vectors = test::makeFieldVolume(dims, 3, [&](glm::ivec3 p, float* v) {
        v[0] = float(-(p.y - c));
        v[1] = float(p.x - c);
        v[2] = 0.0f;
    });
    const NoiseGrid grid = whiteNoise(dims, 2017);
    const auto noise = test::makeFieldVolume(
        dims, 1, [&](glm::ivec3 p, float* v) { *v = grid.values[grid.index(p.x, p.y, p.z)]; });
    const LicNoiseField noiseField(*noise);
    const double toUnit = 1.0 / (kSize - 1);

    SplitMix64 rng(5);
    std::vector<glm::ivec3> samples;  // voxels whose circle stays inside the box, off the axis
    while (samples.size() < 2000) {
        const glm::ivec3 p(int(rng.below(kSize)), int(rng.below(kSize)), int(rng.below(kSize)));
        const double r = glm::length(glm::dvec2(p.x - c, p.y - c));
        if (r >= 2.0 && r <= c - 2.0)
            samples.push_back(p);
    }
    // The continuous line integral: the box kernel's mean over the exact arc [-8, 8] voxels,
    // by the trapezoidal rule at 1/64 voxel.
    std::vector<double> continuous;
    for (const glm::ivec3& s : samples) {
        const double r = glm::length(glm::dvec2(s.x - c, s.y - c));
        const double phi = std::atan2(s.y - c, s.x - c);
        const int n = int(kArc * 64);
        double sum = 0;
        for (int k = -n; k <= n; ++k) {
            const double a = phi + k / 64.0 / r;
            const double w = (k == -n || k == n) ? 0.5 : 1.0;
            sum += w * noiseField.sample(glm::dvec3(c + r * std::cos(a), c + r * std::sin(a), s.z) *
                                         toUnit);
        }
        continuous.push_back(sum / (2.0 * n));
    }

    // One LicVolume per integrator, so no configuration change rebuilds a shader.
    Network network;
    auto& vin = network.emplace<test::VolumeInput>("vectors");
    auto& nin = network.emplace<test::VolumeInput>("noise");
    vin.set(vectors);
    nin.set(noise);
    std::vector<LicVolume*> lics;
    for (const char* integrator : {"euler", "rk4"}) {
        auto& l = network.emplace<LicVolume>(std::string("lic_") + integrator);
        network.connect("vectors.volume", l.identifier() + ".vectors");
        network.connect("noise.volume", l.identifier() + ".noise");
        Pipeline::set(l, "integrator", integrator);
        // Steps in vector voxels and the plain mean: what the reference computes.
        Pipeline::set(l, "units", "voxels");
        Pipeline::set(l, "contrast", "none");
        lics.push_back(&l);
    }
    network.compile({"lic_euler", "lic_rk4"}).run();  // uploads, shader compiles

    struct Config {
        LicVolume* lic;
        std::string integrator;
        double h;
        std::vector<double> dispatch, timer;
    };
    std::vector<Config> configs;
    for (std::size_t i = 0; i < lics.size(); ++i) {
        for (double h : {2.0, 1.0, 0.5, 0.25})
            configs.push_back({lics[i], i == 0 ? "euler" : "rk4", h, {}, {}});
    }
    const auto runConfig = [&](Config& config) {
        Pipeline::set(*config.lic, "stepLength", config.h);
        Pipeline::set(*config.lic, "steps", int(std::lround(kArc / config.h)));
        config.lic->invalidate(InvalidationLevel::Output);
        network.compile({config.lic->identifier()}).run();
    };
    // Round robin, so that the load of a shared machine spreads over every configuration.
    for (int r = -1; r < o.frames; ++r) {
        for (Config& config : configs) {
            runConfig(config);
            if (r < 0)
                continue;
            const Json stats = config.lic->statistics();
            config.dispatch.push_back(stats["dispatchMilliseconds"].get<double>());
            config.timer.push_back(stats["gpuMilliseconds"].get<double>());
        }
    }

    std::printf(
        "\n### lic: integrator x step length (%d^3 solid-body rotation, white noise, box kernel, "
        "streamlines %g voxels each way)\n\n",
        kSize, kArc);
    std::printf(
        "| integrator | step (voxels) | steps each way | dispatch ms (median) | GPU timer ms | "
        "RMSE vs "
        "exact circle, same samples | max | RMSE vs continuous integral | max |\n"
        "|---|---|---|---|---|---|---|---|---|\n");
    Plot plot;
    for (Config& config : configs) {
        runConfig(config);
        const auto out =
            static_cast<const VolumeOutport*>(config.lic->outport("volume"))->getData();
        const int steps = int(std::lround(kArc / config.h));
        ErrorStats same, cont;
        for (std::size_t i = 0; i < samples.size(); ++i) {
            const glm::ivec3 s = samples[i];
            const double r = glm::length(glm::dvec2(s.x - c, s.y - c));
            const double phi = std::atan2(s.y - c, s.x - c);
            double sum = 0;
            for (int k = -steps; k <= steps; ++k) {
                const double a = phi + k * config.h / r;  // unit speed: angle = arc / r
                sum += noiseField.sample(glm::dvec3(c + r * std::cos(a), c + r * std::sin(a), s.z) *
                                         toUnit);
            }
            const double gpu = out->value(s.x, s.y, s.z, 0);
            same.add(gpu - sum / (2 * steps + 1));
            cont.add(gpu - continuous[i]);
        }
        const double ms = median(config.dispatch);
        std::printf("| %s | %g | %d | %.1f | %.1f | %.3g | %.3g | %.3g | %.3g |\n",
                    config.integrator.c_str(), config.h, steps, ms, median(config.timer),
                    same.rmse(), same.max(), cont.rmse(), cont.max());
        std::fflush(stdout);
        plot.add(config.integrator + ", vs continuous", ms, cont.rmse());
        plot.add(config.integrator + ", vs same samples", ms, same.rmse());
    }
    plot.write(o, "lic",
               "LIC " + std::to_string(kSize) + "^3: RMS intensity error vs time (steps 2 to 0.25)",
               "ms per volume, dispatch to glFinish (median)", "RMSE (intensity)");
}

// ---- quad stacks: sort, pages, overflow --------------------------------------------------

// A quad in the plane z = z0 + slopeX x + slopeY y, covering the pixels [x0, x1) x [y0, y1)
// (image rows) of the orthographic view [-1, 1]^2.
struct StackQuad {
    glm::ivec4 pixels{0};
    double z0 = 0, slopeX = 0, slopeY = 0;
    glm::dvec3 color{0.0};
    double opacity = 0;
    glm::dvec4 stored{0.0};  // what the A-buffer stores: shaded, 8 bits per channel
};

// 8-bit storage rounds to the nearest step; half-way values may round either way, so the
// scene keeps clear of them.
bool nearHalfStep(double v) {
    const double scaled = v * 255.0;
    return std::abs(scaled - std::floor(scaled) - 0.5) < 0.02;
}

// `count` tilted quads at depths spread over t in [8, 12], in random draw order. Each plane
// stays within 0.4 of the depth gap of its centre over the view, so no two intersect: every
// pixel's order is exact, and the error left is the renderer's. `full`: every quad covers the
// image; else a random rectangle of whole pixels (edges on pixel borders, half a pixel from
// every sample), so the depth complexity varies over the image.
std::vector<StackQuad> quadStack(int count, bool full, glm::ivec2 size, double opacityLow,
                                 double opacityHigh, std::uint64_t seed) {
    SplitMix64 rng(seed);
    const double gap = 4.0 / count;
    std::vector<StackQuad> quads;
    for (int i = 0; i < count; ++i) {
        StackQuad q;
        q.z0 = 2.0 - gap * (i + 0.5);
        q.slopeX = 0.2 * gap * (2.0 * rng.uniform() - 1.0);
        q.slopeY = 0.2 * gap * (2.0 * rng.uniform() - 1.0);
        if (full) {
            q.pixels = {0, 0, size.x, size.y};
        } else {
            const int w = std::max(1, int(size.x * (0.2 + 0.8 * rng.uniform())));
            const int h = std::max(1, int(size.y * (0.2 + 0.8 * rng.uniform())));
            const int x0 = int(rng.below(std::uint64_t(size.x - w + 1)));
            const int y0 = int(rng.below(std::uint64_t(size.y - h + 1)));
            q.pixels = {x0, y0, x0 + w, y0 + h};
        }
        const double facing = 1.0 / std::sqrt(1.0 + q.slopeX * q.slopeX + q.slopeY * q.slopeY);
        for (;;) {
            q.color = glm::dvec3(0.1 + 0.8 * rng.uniform(), 0.1 + 0.8 * rng.uniform(),
                                 0.1 + 0.8 * rng.uniform());
            q.opacity = opacityLow + (opacityHigh - opacityLow) * rng.uniform();
            const glm::dvec3 shaded =
                glm::clamp(q.color * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * facing) +
                               glm::dvec3(STRATA_SHADING_SPECULAR *
                                          std::pow(facing, STRATA_SHADING_SHININESS)),
                           0.0, 1.0);
            if (!nearHalfStep(shaded.r) && !nearHalfStep(shaded.g) && !nearHalfStep(shaded.b) &&
                !nearHalfStep(q.opacity))
                break;
        }
        q.stored = test::storedFragment(q.color, q.opacity, facing);
        quads.push_back(q);
    }
    for (std::size_t i = quads.size() - 1; i > 0; --i)
        std::swap(quads[i], quads[rng.below(i + 1)]);
    return quads;
}

std::shared_ptr<Mesh> stackMesh(const StackQuad& q, glm::ivec2 size, bool full) {
    // Full quads reach past the view; the others end on pixel borders.
    const double x0 = full ? -1.5 : -1.0 + 2.0 * q.pixels.x / size.x;
    const double x1 = full ? 1.5 : -1.0 + 2.0 * q.pixels.z / size.x;
    const double yTop = full ? 1.5 : 1.0 - 2.0 * q.pixels.y / size.y;
    const double yBottom = full ? -1.5 : 1.0 - 2.0 * q.pixels.w / size.y;
    auto mesh = std::make_shared<Mesh>();
    const glm::vec3 n = glm::normalize(glm::vec3(float(-q.slopeX), float(-q.slopeY), 1.0f));
    for (glm::dvec2 c : {glm::dvec2(x0, yBottom), glm::dvec2(x1, yBottom), glm::dvec2(x1, yTop),
                         glm::dvec2(x0, yTop)}) {
        mesh->positions.emplace_back(float(c.x), float(c.y),
                                     float(q.z0 + q.slopeX * c.x + q.slopeY * c.y));
        mesh->normals.push_back(n);
    }
    mesh->triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh->color = glm::vec3(q.color);
    mesh->opacity = float(q.opacity);
    return mesh;
}

// A quad stack in a pipeline, with each pixel's exact fragment list.
struct QuadScene {
    std::vector<StackQuad> quads;
    glm::ivec2 size;
    Camera camera = test::orthoCamera();
    std::vector<std::vector<ReferenceFragment>> fragments;  // per pixel, image rows
    std::unique_ptr<Pipeline> pipeline;

    QuadScene(int count, bool full, glm::ivec2 imageSize, double opacityLow, double opacityHigh,
              std::uint64_t seed)
        : quads(quadStack(count, full, imageSize, opacityLow, opacityHigh, seed)),
          size(imageSize),
          pipeline(std::make_unique<Pipeline>(count, 0)) {
        pipeline->setCamera(camera, size);
        for (int i = 0; i < count; ++i)
            pipeline->setMesh(i, stackMesh(quads[std::size_t(i)], size, full));
        for (int y = 0; y < size.y; ++y) {
            for (int x = 0; x < size.x; ++x) {
                const test::Ray ray = test::pixelRay(camera, size, x, y);
                std::vector<ReferenceFragment> list;
                for (const StackQuad& q : quads) {
                    if (x < q.pixels.x || x >= q.pixels.z || y < q.pixels.y || y >= q.pixels.w)
                        continue;
                    const double z = q.z0 + q.slopeX * ray.origin.x + q.slopeY * ray.origin.y;
                    list.push_back({ray.origin.z - z, glm::dvec3(q.stored), q.stored.a});
                }
                fragments.push_back(std::move(list));
            }
        }
    }
    // The exact image; with a limit, what the overflow policy `nearest` promises.
    std::vector<glm::dvec4> reference(std::size_t limit = 0) const {
        std::vector<glm::dvec4> out;
        for (const auto& list : fragments) {
            out.push_back(limit ? compositeReferenceNearest(list, limit, glm::dvec4(0.0), INFINITY,
                                                            kBackground, false)
                                : compositeReference(list, glm::dvec4(0.0), INFINITY, kBackground));
        }
        return out;
    }
    std::size_t maxDepthComplexity() const {
        std::size_t m = 0;
        for (const auto& list : fragments)
            m = std::max(m, list.size());
        return m;
    }
    double meanDepthComplexity() const {
        double sum = 0;
        for (const auto& list : fragments)
            sum += double(list.size());
        return sum / double(fragments.size());
    }
};

void sortKnob(const Options& o) {
    const glm::ivec2 size(o.size);
    std::printf(
        "\n### sort: HybridCompositor sort (%dx%d, N full-screen tilted quads at opacity 0.15 to "
        "0.45 drawn in random depth order, paged list)\n\n",
        size.x, size.y);
    std::printf(
        "| fragments per pixel N | sort | insertionSortMax | resolve ms | frame ms | RMSE | max "
        "error |\n|---|---|---|---|---|---|---|\n");
    struct Variant {
        const char* name;
        const char* series;  // short, for the plot's legend
        bool sort;
        int insertionMax;
    };
    const Variant variants[] = {
        {"off", "off", false, 16},
        {"insertion only", "insertion", true, 1024},
        {"shell only", "shell", true, 1},
        {"default (insertion up to 16, then shell)", "default (16)", true, 16}};
    Plot plot;
    for (int count : {4, 16, 64}) {
        QuadScene scene(count, true, size, 0.15, 0.45, 11 + std::uint64_t(count));
        const auto exact = scene.reference();
        for (const Variant& v : variants) {
            Pipeline::set(scene.pipeline->compose(), "sort", v.sort);
            Pipeline::set(scene.pipeline->compose(), "insertionSortMax", v.insertionMax);
            const auto m = scene.pipeline->measure(o.frames);
            const ErrorStats e = imageError(scene.pipeline->image(), exact);
            std::printf("| %d | %s | %d | %.1f | %.1f | %.3g | %.3g |\n", count, v.name,
                        v.insertionMax, m.resolve, m.frame, e.rmse(), e.max());
            std::fflush(stdout);
            plot.add(v.series, m.resolve, e.rmse());
        }
    }
    plot.write(o, "sort",
               "Sorting: RMSE against the reference compositor vs resolve time (N = 4, 16, 64)",
               "resolve GPU ms (median)", "RMSE (RGB)");
}

void pages(const Options& o) {
    const glm::ivec2 size(o.size);
    QuadScene scene(48, false, size, 0.15, 0.45, 23);
    const auto exact = scene.reference();
    const int maxDepth = std::max(64, int(scene.maxDepthComplexity()));
    std::printf(
        "\n### pages: layouts and page sizes (%dx%d, 48 tilted quads of random extent, depth "
        "complexity mean %.1f, max %zu; layered maxDepth %d)\n\n",
        size.x, size.y, scene.meanDepthComplexity(), scene.maxDepthComplexity(), maxDepth);
    std::printf(
        "| layout | page size | capture ms | resolve ms | frame ms | bytes per pixel | RMSE | max "
        "error | exact (max < 2e-5) |\n|---|---|---|---|---|---|---|---|---|\n");
    struct Row {
        const char* layout;
        int pageSize;
    };
    const Row rows[] = {{"linkedList", 0}, {"pagedList", 1},  {"pagedList", 2}, {"pagedList", 4},
                        {"pagedList", 8},  {"pagedList", 16}, {"layered", 0},   {"counted", 0}};
    Plot plot;
    Pipeline& p = *scene.pipeline;
    Pipeline::set(p.collect(), "maxDepth", maxDepth);
    for (const Row& row : rows) {
        Pipeline::set(p.collect(), "layout", row.layout);
        if (row.pageSize)
            Pipeline::set(p.collect(), "pageSize", row.pageSize);
        const auto m = p.measure(o.frames);
        const ErrorStats e = imageError(p.image(), exact);
        std::printf("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.3g | %.3g | %s |\n", row.layout,
                    row.pageSize ? std::to_string(row.pageSize).c_str() : "-", m.capture, m.resolve,
                    m.frame, m.collector["bytesPerPixel"].get<double>(), e.rmse(), e.max(),
                    e.max() < 2e-5 ? "yes" : "**no**");
        std::fflush(stdout);
        plot.add(row.pageSize ? "pagedList 1 to 16" : row.layout, m.frame, e.rmse());
    }
    plot.write(o, "pages",
               "Layouts and page sizes: RMSE vs frame time (the error is float rounding)",
               "capture + resolve GPU ms (median)", "RMSE (RGB)", false);
}

void overflow(const Options& o) {
    const glm::ivec2 size(o.size);
    QuadScene scene(48, false, size, 0.1, 0.35, 37);
    const auto exact = scene.reference();
    const int unbounded = std::max(64, int(scene.maxDepthComplexity()));
    std::printf(
        "\n### overflow: per-pixel limit x policy (%dx%d, 48 tilted quads of random extent at "
        "opacity 0.1 to 0.35, depth complexity mean %.1f, max %zu)\n\n",
        size.x, size.y, scene.meanDepthComplexity(), scene.maxDepthComplexity());
    std::printf(
        "| which limit | per-pixel limit | policy | overflow pixels | capture ms | resolve ms | "
        "frame ms "
        "| "
        "RMSE vs unbounded | max error | max deviation from the policy's reference |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    Plot plot;
    Pipeline& p = *scene.pipeline;
    for (const char* layout : {"layered", "pagedList"}) {
        const bool layered = std::string(layout) == "layered";
        Pipeline::set(p.collect(), "layout", layout);
        for (const char* policy : {"nearest", "mark"}) {
            Pipeline::set(p.collect(), "overflow", policy);
            for (int limit : {2, 4, 8, 16, 32, unbounded}) {
                Pipeline::set(p.collect(), "maxDepth", layered ? limit : unbounded);
                Pipeline::set(p.compose(), "maxFragments", layered ? 128 : limit);
                const auto m = p.measure(o.frames);
                const ErrorStats e = imageError(p.image(), exact);
                std::string policyCheck = "-";
                if (std::string(policy) == "nearest" && limit < unbounded) {
                    policyCheck =
                        num(imageError(p.image(), scene.reference(std::size_t(limit))).max());
                }
                std::printf("| %s | %d | %s | %d | %.1f | %.1f | %.1f | %.3g | %.3g | %s |\n",
                            layered ? "layered maxDepth" : "pagedList, resolve maxFragments", limit,
                            policy, m.compositor["overflowPixels"].get<int>(), m.capture, m.resolve,
                            m.frame, e.rmse(), e.max(), policyCheck.c_str());
                std::fflush(stdout);
                plot.add(std::string(layered ? "layered, " : "pagedList, ") + policy, m.frame,
                         e.rmse());
            }
        }
    }
    Pipeline::set(p.compose(), "maxFragments", 128);
    plot.write(o, "overflow",
               "Overflow: RMSE against the unbounded frame vs frame time (limits 2 to 64)",
               "capture + resolve GPU ms (median)", "RMSE (RGB)");
}

// ---- efd: early fragment discarding while the camera moves ------------------------------

struct Moving {
    double frame = 0, capture = 0, resolve = 0;
    double stored = 0, discarded = 0;  // fragments per frame (means)
    ErrorStats error;
};

// Renders three still frames, then orbits `frames` + 2 steps of 3 degrees with cameraMoving on
// (the first two are warm-up), then the same cameras with discarding off: the exact frames.
Moving moving(Pipeline& p, int frames, bool discard, double margin) {
    FragmentCollector& collect = p.collect();
    const Camera start = collect.camera().get();
    Pipeline::set(collect, "earlyDiscard", discard);
    Pipeline::set(collect, "discardMargin", margin);
    Pipeline::set(collect, "cameraMoving", false);
    for (int w = 0; w < 3; ++w)
        p.run();
    Pipeline::set(collect, "cameraMoving", true);
    std::vector<double> frame, capture, resolve;
    std::vector<Image> images;
    Moving out;
    Camera c = start;
    for (int f = -2; f < frames; ++f) {
        c.orbit(3.0, 0.0);
        collect.camera().set(c);
        const Pipeline::Frame fr = p.run();
        if (f < 0)
            continue;
        frame.push_back(fr.capture + fr.resolve);
        capture.push_back(fr.capture);
        resolve.push_back(fr.resolve);
        out.stored += fr.collector.value("fragments", 0.0) / frames;
        out.discarded += fr.collector.value("discardedFragments", 0.0) / frames;
        images.push_back(p.image());
    }
    out.frame = median(frame);
    out.capture = median(capture);
    out.resolve = median(resolve);
    Pipeline::set(collect, "earlyDiscard", false);
    Pipeline::set(collect, "cameraMoving", false);
    c = start;
    for (int f = -2; f < frames; ++f) {
        c.orbit(3.0, 0.0);
        collect.camera().set(c);
        p.run();
        if (f < 0)
            continue;
        out.error = imageError(images[std::size_t(f)], p.image(), out.error);
    }
    collect.camera().set(start);
    return out;
}

void efd(const Options& o) {
    const glm::ivec2 size(o.size);
    Pipeline p(6, 0);
    Camera camera;
    camera.from = {0, -1, 6};
    camera.to = {0.6, 0, 0};
    p.setCamera(camera, size);
    std::printf(
        "\n### efd: early fragment discarding margin (%dx%d, six nested spheres, orbiting 3 "
        "degrees a frame, depthOpacity 0.99)\n\n",
        size.x, size.y);
    std::printf(
        "| sphere opacity | discarding | margin | capture ms | resolve ms | frame ms | fragments "
        "stored per frame | discarded per frame | RMSE vs exact frame | max error |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    Plot plot;
    for (float opacity : {0.6f, 0.9f}) {
        for (int i = 0; i < 6; ++i) {
            auto m = std::make_shared<Mesh>(uvSphere({0.25 * i, 0, 0}, 1.0 + 0.2 * i, 96, 48));
            m->color = {0.2f + 0.12f * i, 0.5f, 0.8f - 0.12f * i};
            m->opacity = opacity;
            p.setMesh(i, m);
        }
        const std::string series = num(opacity, "%.1f");
        const Moving off = moving(p, o.frames, false, 0.0);
        // The exact frames' time, as a lone point (log axes drop zeros).
        plot.add(series + ", off (at 1e-4)", off.frame, 1e-4);
        std::printf("| %.1f | off | - | %.1f | %.1f | %.1f | %.0f | 0 | 0 | 0 |\n", opacity,
                    off.capture, off.resolve, off.frame, off.stored);
        std::fflush(stdout);
        for (double margin : {0.0, 0.01, 0.02, 0.05, 0.1, 0.2}) {
            const Moving m = moving(p, o.frames, true, margin);
            std::printf("| %.1f | on | %g %% | %.1f | %.1f | %.1f | %.0f | %.0f | %.3g | %.3g |\n",
                        opacity, 100 * margin, m.capture, m.resolve, m.frame, m.stored, m.discarded,
                        m.error.rmse(), m.error.max());
            std::fflush(stdout);
            plot.add(series + ", margin 0-20 %", m.frame, m.error.rmse());
        }
    }
    plot.write(o, "efd",
               "Early discarding while orbiting: RMSE vs frame time (sphere opacity 0.6, 0.9)",
               "capture + resolve GPU ms (median)", "RMSE (RGB) against the exact frame");
}

// ---- cutoff: ChargeVolume against the exact sum -----------------------------------------

double trilinear(const Volume& v, const glm::dvec3& posWorld) {
    const glm::dvec3 index = (posWorld - v.origin) / v.spacing;
    const glm::ivec3 i0 =
        glm::clamp(glm::ivec3(glm::floor(index)), glm::ivec3(0), v.dimensions - glm::ivec3(2));
    const glm::dvec3 f = glm::clamp(index - glm::dvec3(i0), 0.0, 1.0);
    double sum = 0;
    for (int k = 0; k < 8; ++k) {
        const glm::ivec3 d(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        const double w = (d.x ? f.x : 1 - f.x) * (d.y ? f.y : 1 - f.y) * (d.z ? f.z : 1 - f.z);
        sum += w * v.value(i0.x + d.x, i0.y + d.y, i0.z + d.z);
    }
    return sum;
}

void cutoff(const Options& o) {
    const int repeats = std::min(o.frames, 3);
    Network network;
    auto& source = network.emplace<MoleculeSource>("molecule");
    auto& charge = network.emplace<ChargeVolume>("charge");
    network.connect("molecule.molecule", "charge.input");
    Pipeline::set(source, "file", o.data + "/hca-bind_hca.pqr");
    network.compile({"molecule"}).run();
    const auto molecule =
        static_cast<const MoleculeOutport*>(source.outport("molecule"))->getData();
    constexpr double kPadding = 5.0;
    Pipeline::set(charge, "padding", kPadding);
    std::vector<PointCharge> charges = chargesOf(*molecule, PotentialParameters{}.minimumRadius);
    std::erase_if(charges, [](const PointCharge& q) { return q.charge == 0.0; });

    // Random points in the padded box, which every grid covers.
    const Bounds box = molecule->bounds();
    SplitMix64 rng(7);
    std::vector<glm::dvec3> points;
    for (int i = 0; i < 20000; ++i) {
        const glm::dvec3 u(rng.uniform(), rng.uniform(), rng.uniform());
        points.push_back(box.min - kPadding + u * (box.size() + 2 * kPadding));
    }
    std::printf(
        "\n### cutoff: ChargeVolume cutoff x spacing (hca-bind_hca.pqr, %zu charged atoms, "
        "dielectric 78.54, padding %g Å; GPU ms median of %d)\n\n",
        charges.size(), kPadding, repeats);
    std::printf(
        "| screening | spacing (Å) | grid | cutoff (Å) | GPU ms | RMSE at voxels (kT/e) | max | "
        "RMSE at points, trilinear (kT/e) | max |\n|---|---|---|---|---|---|---|---|---|\n");
    Plot plot;
    for (double debye : {0.0, 7.85}) {
        PotentialParameters params;
        params.debyeLength = debye;
        std::vector<double> exactAtPoints;
        for (const glm::dvec3& q : points)
            exactAtPoints.push_back(potentialAt(q, charges, params));
        const std::string screening = debye > 0 ? "Debye 7.85 Å" : "none";
        for (double spacing : {2.0, 1.5, 1.0, 0.75}) {
            const PotentialGrid grid = gridAround(box, spacing, kPadding);
            std::vector<glm::ivec3> voxels;
            std::vector<double> exactAtVoxels;
            for (int i = 0; i < 5000; ++i) {
                const glm::ivec3 v(int(rng.below(std::uint64_t(grid.dimensions.x))),
                                   int(rng.below(std::uint64_t(grid.dimensions.y))),
                                   int(rng.below(std::uint64_t(grid.dimensions.z))));
                voxels.push_back(v);
                exactAtVoxels.push_back(potentialAt(grid.position(v.x, v.y, v.z), charges, params));
            }
            for (double cut : {8.0, 12.0, 16.0, 24.0, 0.0}) {
                Pipeline::set(charge, "spacing", spacing);
                Pipeline::set(charge, "ionicStrength", 0.0);
                Pipeline::set(charge, "debyeLength", debye);
                Pipeline::set(charge, "cutoff", cut);
                std::vector<double> times;
                for (int r = -1; r < repeats; ++r) {
                    charge.invalidate(InvalidationLevel::Output);
                    network.compile({"charge"}).run();
                    if (r >= 0)
                        times.push_back(
                            charge.statistics()["gpuMilliseconds"]["potential"].get<double>());
                }
                const auto volume =
                    static_cast<const VolumeOutport*>(charge.outport("volume"))->getData();
                ErrorStats atVoxels, atPoints;
                for (std::size_t i = 0; i < voxels.size(); ++i)
                    atVoxels.add(volume->value(voxels[i].x, voxels[i].y, voxels[i].z) -
                                 exactAtVoxels[i]);
                for (std::size_t i = 0; i < points.size(); ++i)
                    atPoints.add(trilinear(*volume, points[i]) - exactAtPoints[i]);
                const double ms = median(times);
                std::printf("| %s | %g | %d x %d x %d | %s | %.1f | %.3g | %.3g | %.3g | %.3g |\n",
                            screening.c_str(), spacing, grid.dimensions.x, grid.dimensions.y,
                            grid.dimensions.z, cut > 0 ? num(cut, "%g").c_str() : "none (exact)",
                            ms, atVoxels.rmse(), atVoxels.max(), atPoints.rmse(), atPoints.max());
                std::fflush(stdout);
                plot.add((debye > 0 ? "screened, h " : "unscreened, h ") + num(spacing, "%g"), ms,
                         atPoints.rmse());
            }
        }
    }
    plot.write(o, "cutoff",
               "Potential: RMSE at random points vs GPU time (cutoff 8, 12, 16, 24 A, none)",
               "ChargeVolume GPU ms (median)", "RMSE (kT/e)");
}

// ---- antialias: supersampling against 16 samples ----------------------------------------

void antialias(const Options& o) {
    MoleculeReadOptions read;
    read.dropWaters = true;
    auto molecule = readMolecule(o.data + "/1CA2.pdb", read).molecule;
    molecule->bonds = computeBonds(molecule->atoms, 0.45);
    auto ribbon = buildRibbon(*molecule, RibbonSettings{});
    ribbon->opacity = 0.6f;
    // The camera of workspaces/protein.json.
    Camera camera;
    camera.from = {-7.3, 110.0, 90.0};
    camera.to = {-7.3, 0.5, 16.8};
    camera.up = {0.0, 0.0, 1.0};
    camera.fovY = 35.0;
    camera.nearPlane = 1.0;
    camera.farPlane = 1000.0;
    const glm::ivec2 size(o.size);
    Pipeline p(2, 0);
    p.setMesh(0, LicoriceMesh::build(*molecule, LicoriceSettings{}));
    p.setMesh(1, ribbon);
    p.setCamera(camera, size);
    Pipeline::set(p.collect(), "layout", "pagedList");
    std::printf(
        "\n### antialias: FragmentCollector samples (%dx%d, 1CA2: opaque licorice, ribbons at "
        "60 %%, the camera of protein.json; reference: 16 samples)\n\n",
        size.x, size.y);
    std::printf(
        "| samples | capture ms | resolve ms | downsample ms | frame ms | frame / samples 1 | "
        "A-buffer MiB | RMSE vs 16 | max error | pixels off by > 1/255 |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n");
    struct Row {
        int samples;
        double capture = 0, resolve = 0, downsample = 0, frame = 0, mib = 0;
        Image image;
    };
    std::vector<Row> rows;
    for (int samples : {1, 4, 9, 16, 64}) {
        Pipeline::set(p.collect(), "samples", samples);
        // 64 samples is the reference's own check, measured once (it is slow).
        const int frames = samples == 64 ? 1 : o.frames;
        std::vector<double> capture, resolve, downsample, frame;
        Row row{samples};
        for (int f = -2; f < frames; ++f) {
            const Pipeline::Frame fr = p.run();
            if (f < 0)
                continue;
            const Json& ms = fr.compositor["gpuMilliseconds"];
            capture.push_back(fr.capture);
            resolve.push_back(fr.resolve);
            downsample.push_back(ms.value("downsample", 0.0));
            frame.push_back(fr.capture + totalGpuMilliseconds(fr.compositor));
            row.mib = fr.collector.value("bytesAllocated", 0.0) / (1024.0 * 1024.0);
        }
        row.capture = median(capture);
        row.resolve = median(resolve);
        row.downsample = median(downsample);
        row.frame = median(frame);
        row.image = p.image();
        rows.push_back(std::move(row));
    }
    const Image& reference = rows[3].image;  // 16 samples
    Plot plot;
    for (const Row& row : rows) {
        const ErrorStats e = imageError(row.image, reference, ErrorStats{});
        std::size_t off = 0;
        for (std::size_t i = 0; i < reference.color.size(); ++i) {
            const glm::vec4 d = glm::abs(row.image.color[i] - reference.color[i]);
            off += std::max({d.r, d.g, d.b}) > 1.0f / 255.0f ? 1 : 0;
        }
        std::printf("| %d%s | %.1f | %.1f | %.2f | %.1f | %.2f | %.1f | %.3g | %.3g | %.2f %% |\n",
                    row.samples, row.samples == 64 ? " (1 run)" : "", row.capture, row.resolve,
                    row.downsample, row.frame, row.frame / rows[0].frame, row.mib, e.rmse(),
                    e.max(), 100.0 * double(off) / double(reference.color.size()));
        std::fflush(stdout);
        if (row.samples == 16) {
            plot.add("16 (reference, 1e-4)", row.frame, 1e-4);
        } else if (row.samples == 64) {
            plot.add("64 against 16", row.frame, e.rmse());
        } else {
            plot.add("samples 1, 4, 9", row.frame, e.rmse());
        }
    }
    plot.write(o, "antialias", "Supersampling on the protein: RMSE vs frame time",
               "capture + resolve + downsample GPU ms (median)", "RMSE (RGB) against 16 samples");
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    bench::Options o;
    const char* usage =
        "usage: strata_bench_accuracy [--frames N] [--size S] [--docs DIR] [--data DIR] "
        "[--only sampling,lic,sort,pages,efd,overflow,cutoff,antialias]\n";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc) {
            o.frames = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--size" && i + 1 < argc) {
            o.size = std::max(16, std::atoi(argv[++i]));
        } else if (a == "--docs" && i + 1 < argc) {
            o.docs = argv[++i];
        } else if (a == "--data" && i + 1 < argc) {
            o.data = argv[++i];
        } else if (a == "--only" && i + 1 < argc) {
            std::stringstream list(argv[++i]);
            for (std::string knob; std::getline(list, knob, ',');) {
                if (std::find(bench::kKnobs.begin(), bench::kKnobs.end(), knob) ==
                    bench::kKnobs.end()) {
                    std::fprintf(stderr, "strata_bench_accuracy: unknown knob '%s'\n%s",
                                 knob.c_str(), usage);
                    return 2;
                }
                o.only.insert(knob);
            }
        } else {
            std::fprintf(stderr, "%s", usage);
            return 2;
        }
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);  // shader search path
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s; medians of %d runs; images %dx%d\n", info.renderer.c_str(),
                    info.version.c_str(), o.frames, o.size, o.size);
        const auto start = std::chrono::steady_clock::now();
        const std::pair<const char*, void (*)(const bench::Options&)> knobs[] = {
            {"sampling", bench::sampling}, {"lic", bench::lic},
            {"sort", bench::sortKnob},     {"pages", bench::pages},
            {"efd", bench::efd},           {"overflow", bench::overflow},
            {"cutoff", bench::cutoff},     {"antialias", bench::antialias}};
        for (const auto& [name, run] : knobs) {
            if (!o.wants(name))
                continue;
            const auto knobStart = std::chrono::steady_clock::now();
            run(o);
            std::printf("\n(%s: %.0f s)\n", name,
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - knobStart)
                            .count());
            std::fflush(stdout);
        }
        std::printf(
            "\ntotal: %.0f s\n",
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_accuracy: %s\n", e.what());
        return 1;
    }
    return 0;
}
