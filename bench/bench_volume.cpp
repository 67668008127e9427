// Volume ray casting benchmarks (issue 4): what accuracy costs, where the frame time goes, and
// what empty-space skipping and early ray termination save. Every time is the median over
// repeated frames of GPU timer queries (capture: everything the FragmentCollector timed;
// resolve: the compositor's pass, which sorts, ray casts and merges); ratios compare rows
// measured in the same run.
//
//   strata_bench_volume [--frames N] [--svg DIR] [--only accuracy|performance|skipping|persample]
//                       [--accuracy-size S]
//                       persample: [--variant NAME=GLSL_DIR[,property=json]...]...
//                                  [--scenes analytic,carotid] [--sizes 400,800] [--rate R]
//                                  [--shading on|off]
//
// accuracy:    an analytic scene (a slab of varying extinction between two transparent quads,
//              a tilted transparent quad through it), orthographic, so every pixel has a
//              closed-form answer; sweeps sampling rate, jitter, step splitting and the
//              early-termination threshold; RMSE and max error of RGB against that answer.
//              Writes DIR/volume_error_vs_time.svg and DIR/volume_termination.svg.
// performance: data/carotid.vtk ray cast alone and with the transparent lumen surface
//              (data/carotid_lumen.vtp) at 400^2 and 800^2, with the shares of capture, sort
//              and ray marching.
// skipping:    the sparse carotid volume with empty-space skipping off and on, and early
//              termination off and on.
// persample:   the time per ray step, volume only (strata_bench_peer's analytic 128^3 volume
//              and the carotid), A/B of shader folders (each variant compiles with its folder
//              first on the search path, STRATA_GLSL_DIR; empty: the project's) and compositor
//              properties, frames interleaved; the largest RGBA difference from the first
//              variant's image. Only with --only persample.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>

#include "../tests/gl/volume_fixture.h"
#include "analytic_field.h"
#include "core/processor_factory.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "io/volume_reader.h"
#include "io/vtk_mesh_reader.h"
#include "plot.h"
#include "ramp_scene.h"

namespace strata::bench {
namespace {

using test::exactComposite;
using test::Layer;
using test::Medium;
using test::VolumeScene;

struct Options {
    int frames = 5;
    int accuracySize = 192;
    std::string svgDir = "docs";
    std::string only;
    // persample
    std::vector<std::string> variants;
    std::vector<std::string> scenes{"analytic", "carotid"};
    std::vector<int> sizes{400, 800};
    double rate = 1.0;
    bool shading = false;
};

std::vector<std::string> splitList(const std::string& s) {
    std::vector<std::string> out;
    std::size_t start = 0;
    for (std::size_t c; (c = s.find(',', start)) != std::string::npos; start = c + 1)
        out.push_back(s.substr(start, c - start));
    out.push_back(s.substr(start));
    return out;
}

struct Measured {
    double capture = 0, resolve = 0;
    Json compositor;
    Image image;
};

// Two warm-up frames (shader compiles, llvmpipe's first-dispatch code generation), then
// `frames` measured ones; each frame re-runs capture and resolve.
Measured measure(VolumeScene& scene, int frames) {
    std::vector<double> capture, resolve;
    Measured m;
    for (int f = -2; f < frames; ++f) {
        scene.collect().invalidate(InvalidationLevel::Output);
        m.image = scene.render();
        if (f < 0)
            continue;
        capture.push_back(totalGpuMilliseconds(scene.collect().statistics()));
        m.compositor = scene.compose().statistics();
        resolve.push_back(m.compositor["gpuMilliseconds"]["resolve"].get<double>());
    }
    m.capture = median(capture);
    m.resolve = median(resolve);
    return m;
}

// ---- accuracy ----------------------------------------------------------------------------

struct ImageError {
    double rmse = 0, max = 0;
};

ImageError accuracyError(const Image& image, const Ramp& ramp, const Camera& camera,
                         glm::ivec2 size, const glm::dvec4& background) {
    const double facing = 1.0 / std::sqrt(1.0 + 0.36 + 0.09);
    const glm::dvec4 tilted = test::storedFragment(kTilted, 0.45, facing);
    double sum = 0;
    ImageError e;
    for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
            const test::Ray ray = test::pixelRay(camera, size, x, y);
            const double tf = 10.0 - (0.6 * ray.origin.x + 0.3 * ray.origin.y);
            const double d1 = ramp.depthTo(tf), d = ramp.depthTo(14.0);
            // Constant colour: each part of the slab acts as a homogeneous medium with its
            // optical depth.
            const glm::dvec4 exact =
                exactComposite({{6.0, tf, d1 / (tf - 6.0), ramp.color},
                                {tf, 14.0, (d - d1) / (14.0 - tf), ramp.color}},
                               {{5.0, test::storedFragment(kFront, 0.35)},
                                {tf, tilted},
                                {15.0, test::storedFragment(kBack, 0.6)}},
                               background);
            const glm::vec4 c = image.at(x, y);
            for (int k = 0; k < 3; ++k) {
                const double err = std::abs(double(c[k]) - exact[k]);
                sum += err * err;
                e.max = std::max(e.max, err);
            }
        }
    }
    e.rmse = std::sqrt(sum / (3.0 * size.x * size.y));
    return e;
}

void accuracy(const Options& o) {
    VolumeScene scene(3, 1);
    const glm::ivec2 size(o.accuracySize, o.accuracySize);
    const Camera camera = test::orthoCamera();
    scene.setCamera(camera, size);
    scene.setMesh(0, test::quadAt(5.0, kFront, 0.35));
    scene.setMesh(1, test::quadAt(-5.0, kBack, 0.6));
    scene.setMesh(2, tiltedQuad());
    Ramp ramp;

    std::printf(
        "\n### Accuracy against the closed form (%dx%d, ramp slab with a tilted quad inside)\n\n",
        size.x, size.y);
    std::printf(
        "| samples per voxel | jitter | step splitting | resolve ms | frame ms | steps per ray | "
        "RMSE | max error |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    std::vector<Series> series;
    for (bool split : {true, false}) {
        for (bool jitter : {false, true}) {
            Series s;
            s.name = std::string(split ? "split" : "no split") + (jitter ? ", jitter" : "");
            VolumeScene::set(scene.compose(), "stepSplitting", split);
            VolumeScene::set(scene.compose(), "jitter", jitter);
            for (double rate : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) {
                scene.setVolume(0, ramp.volume(rate));
                const Measured m = measure(scene, o.frames);
                const ImageError e = accuracyError(m.image, ramp, camera, size, scene.background());
                const double steps = m.compositor["volumeSamples"].get<double>() /
                                     m.compositor["volumeRays"].get<double>();
                std::printf("| %.2f | %s | %s | %.2f | %.2f | %.1f | %.3g | %.3g |\n", rate,
                            jitter ? "on" : "off", split ? "on" : "off", m.resolve,
                            m.capture + m.resolve, steps, e.rmse, e.max);
                s.x.push_back(m.resolve);
                s.y.push_back(e.rmse);
            }
            series.push_back(s);
        }
    }
    writePlot(o.svgDir + "/volume_error_vs_time.svg", series,
              {"Ray casting: RMSE against the closed form vs resolve time (llvmpipe)",
               "resolve ms per frame", "RMSE (RGB)", true, true});

    // Early termination needs material that becomes opaque: the same slab 4x as dense.
    ramp.scale = 0.4;
    VolumeScene::set(scene.compose(), "stepSplitting", true);
    VolumeScene::set(scene.compose(), "jitter", false);
    scene.setVolume(0, ramp.volume(2.0));
    std::printf("\n### Early termination (same scene, slab 4x as dense, 2 samples per voxel)\n\n");
    std::printf(
        "| termination opacity | resolve ms | steps per ray | RMSE | max error | time vs 1.0 |\n");
    std::printf("|---|---|---|---|---|---|\n");
    Series term;
    term.name = "termination";
    double first = 0;
    for (double threshold : {1.0, 0.999, 0.99, 0.95, 0.9, 0.8}) {
        VolumeScene::set(scene.compose(), "terminationOpacity", threshold);
        const Measured m = measure(scene, o.frames);
        const ImageError e = accuracyError(m.image, ramp, camera, size, scene.background());
        if (first == 0)
            first = m.resolve;
        std::printf(
            "| %.3f | %.2f | %.1f | %.3g | %.3g | %.2f |\n", threshold, m.resolve,
            m.compositor["volumeSamples"].get<double>() / m.compositor["volumeRays"].get<double>(),
            e.rmse, e.max, m.resolve / first);
        term.x.push_back(m.resolve);
        term.y.push_back(e.rmse);
    }
    VolumeScene::set(scene.compose(), "terminationOpacity", 1.0);
    writePlot(o.svgDir + "/volume_termination.svg", {term},
              {"Early ray termination: RMSE vs resolve time (thresholds 1 to 0.8)",
               "resolve ms per frame", "RMSE (RGB)", true, true});
}

// ---- the carotid scenes ----------------------------------------------------------------

std::shared_ptr<VolumeStyle> vesselStyle() {
    auto s = std::make_shared<VolumeStyle>();
    s->transferFunction.range = {0.0, 580.0};
    s->transferFunction.points = {{0.0, {0.0, 0.0, 0.0, 0.0}},
                                  {140.0, {0.9, 0.55, 0.4, 0.0}},
                                  {200.0, {0.9, 0.3, 0.2, 0.15}},
                                  {300.0, {0.95, 0.2, 0.15, 0.6}},
                                  {580.0, {1.0, 0.9, 0.7, 0.9}}};
    s->samplingRate = 2.0;
    s->shading = true;
    return s;
}

Camera carotidCamera() {
    Camera c;
    c.from = {230.0, -40.0, 110.0};
    c.to = {137.5, 104.0, 23.0};
    c.up = {0.0, 0.0, 1.0};
    c.fovY = 35.0;
    c.nearPlane = 1.0;
    c.farPlane = 2000.0;
    return c;
}

std::shared_ptr<Volume> carotid(std::shared_ptr<VolumeStyle> style) {
    auto v = readVolume(std::string(STRATA_PROJECT_DATA_DIR) + "/carotid.vtk", "scalars");
    v->style = std::move(style);
    return v;
}

std::shared_ptr<Mesh> lumen() {
    auto m = readVtkMesh(std::string(STRATA_PROJECT_DATA_DIR) + "/carotid_lumen.vtp");
    m->color = {0.85f, 0.8f, 0.75f};
    m->opacity = 0.4f;
    return m;
}

// One capture feeding several compositors, each with its own settings: every frame runs all of
// them back to back, so the variants share the machine's load (it is shared with other
// builds) and their ratios are measured in the same time window.
class Variants {
public:
    explicit Variants(int count) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        mesh_ = &network_.emplace<test::MeshInput>("mesh");
        volume_ = &network_.emplace<test::VolumeInput>("volume");
        network_.connect("mesh.mesh", "collect.meshes");
        mesh_->set(test::quadAt(0.0, glm::dvec3(0.0), 0.0));
        for (int i = 0; i < count; ++i) {
            const std::string c = "compose" + std::to_string(i), k = "capture" + std::to_string(i);
            compose_.push_back(&network_.emplace<HybridCompositor>(c));
            network_.emplace<test::ImageCapture>(k);
            network_.connect("collect.fragments", c + ".fragments");
            network_.connect(c + ".image", k + ".image");
        }
    }
    void setMesh(std::shared_ptr<const Mesh> m) { mesh_->set(std::move(m)); }
    void setVolume(std::shared_ptr<const Volume> v) { volume_->set(std::move(v)); }
    void castVolume(int i) {
        network_.connect("volume.volume", "compose" + std::to_string(i) + ".volumes");
    }
    HybridCompositor& compose(int i) { return *compose_[std::size_t(i)]; }
    FragmentCollector& collect() { return *collect_; }
    void set(int i, const char* name, const Json& value) {
        VolumeScene::set(compose(i), name, value);
    }

    // One frame of every compositor (compiles on the first call); their resolve times.
    std::vector<double> frame() {
        if (!plan_)
            plan_.emplace(network_.compile());
        collect_->invalidate(InvalidationLevel::Output);
        plan_->run();
        std::vector<double> out;
        for (HybridCompositor* c : compose_)
            out.push_back(c->statistics()["gpuMilliseconds"]["resolve"].get<double>());
        return out;
    }
    const Image& image(int i) {
        return *static_cast<test::ImageCapture*>(&network_.get("capture" + std::to_string(i)))
                    ->image;
    }

    // Per variant: the median capture and resolve times, the last statistics and image.
    std::vector<Measured> run(int frames) {
        const ExecutionPlan plan = network_.compile();
        std::vector<std::vector<double>> resolve(compose_.size());
        std::vector<double> capture;
        std::vector<Measured> out(compose_.size());
        for (int f = -2; f < frames; ++f) {
            collect_->invalidate(InvalidationLevel::Output);
            plan.run();
            if (f < 0)
                continue;
            capture.push_back(totalGpuMilliseconds(collect_->statistics()));
            for (std::size_t i = 0; i < compose_.size(); ++i) {
                out[i].compositor = compose_[i]->statistics();
                resolve[i].push_back(out[i].compositor["gpuMilliseconds"]["resolve"].get<double>());
            }
        }
        for (std::size_t i = 0; i < compose_.size(); ++i) {
            out[i].capture = median(capture);
            out[i].resolve = median(resolve[i]);
            const auto* capturer =
                static_cast<test::ImageCapture*>(&network_.get("capture" + std::to_string(i)));
            out[i].image = *capturer->image;
        }
        return out;
    }

private:
    Network network_;
    FragmentCollector* collect_;
    test::MeshInput* mesh_;
    test::VolumeInput* volume_;
    std::vector<HybridCompositor*> compose_;
    std::optional<ExecutionPlan> plan_;
};

void performance(const Options& o) {
    const auto volume = carotid(vesselStyle());
    const auto mesh = lumen();
    std::printf(
        "\n### Frame times on data/carotid.vtk (76x49x45, 2 samples per voxel, shading)\n\n");
    std::printf(
        "| size | scene | capture ms | sort ms | ray marching ms | other resolve ms | frame ms "
        "| capture | sort | ray marching |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (int s : {400, 800}) {
        for (bool hybrid : {false, true}) {
            // 0: the frame; 1: without the volume; 2: without the volume and unsorted.
            Variants v(3);
            v.collect().size().set({s, s});
            v.collect().camera().set(carotidCamera());
            v.setVolume(volume);
            v.castVolume(0);
            v.set(2, "sort", false);
            if (hybrid)
                v.setMesh(mesh);
            const auto m = v.run(o.frames);
            const double sort = hybrid ? std::max(0.0, m[1].resolve - m[2].resolve) : 0.0;
            const double march = std::max(0.0, m[0].resolve - m[1].resolve);
            const double other = m[0].resolve - sort - march;
            const double frame = m[0].capture + m[0].resolve;
            std::printf("| %d^2 | %s | %.1f | %s | %.1f | %.1f | %.1f | %.0f %% | %s | %.0f %% |\n",
                        s, hybrid ? "hybrid (volume + lumen at 40 %)" : "volume only", m[0].capture,
                        hybrid ? std::to_string(int(std::lround(sort))).c_str() : "-", march, other,
                        frame, 100 * m[0].capture / frame,
                        hybrid
                            ? (std::to_string(int(std::lround(100 * sort / frame))) + " %").c_str()
                            : "-",
                        100 * march / frame);
        }
    }
    std::printf(
        "\nsort = resolve(no volume) - resolve(no volume, sort off); ray marching = "
        "resolve(volume) - resolve(no volume); other = the rest of the resolve (gather, "
        "composite); all three compositors read the same capture in every frame.\n");
}

void skipping(const Options& o) {
    std::printf(
        "\n### Empty-space skipping and early termination (carotid, 400x400, 2 samples per "
        "voxel)\n\n");
    std::printf(
        "| transfer function | variant | resolve ms | steps per ray | skipped steps per ray "
        "| speed-up | image |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    auto opaqueVessel = std::make_shared<VolumeStyle>(*vesselStyle());
    opaqueVessel->transferFunction.points = {{0.0, {0.0, 0.0, 0.0, 0.0}},
                                             {180.0, {0.9, 0.3, 0.2, 0.0}},
                                             {220.0, {0.9, 0.3, 0.2, 1.0}},
                                             {580.0, {1.0, 0.9, 0.7, 1.0}}};
    struct Variant {
        const char* name;
        bool skip;
        double termination;
    };
    const Variant variants[] = {{"neither", false, 1.0},
                                {"early termination (0.998)", false, 0.998},
                                {"empty-space skipping", true, 1.0},
                                {"both", true, 0.998}};
    for (const auto& [name, style] :
         {std::pair{"vessel (example)", vesselStyle()}, std::pair{"opaque vessel", opaqueVessel}}) {
        Variants v(4);
        v.collect().size().set({400, 400});
        v.collect().camera().set(carotidCamera());
        v.setVolume(carotid(style));
        for (int i = 0; i < 4; ++i) {
            v.castVolume(i);
            v.set(i, "emptySpaceSkipping", variants[i].skip);
            v.set(i, "terminationOpacity", variants[i].termination);
        }
        const auto m = v.run(o.frames);
        for (int i = 0; i < 4; ++i) {
            const double rays = m[std::size_t(i)].compositor["volumeRays"].get<double>();
            double maxDiff = 0;
            for (std::size_t p = 0; p < m[0].image.color.size(); ++p)
                for (int k = 0; k < 4; ++k)
                    maxDiff =
                        std::max(maxDiff, double(std::abs(m[std::size_t(i)].image.color[p][k] -
                                                          m[0].image.color[p][k])));
            char diff[64];
            std::snprintf(diff, sizeof diff, "max diff %.2g", maxDiff);
            std::printf("| %s | %s | %.1f | %.1f | %.1f | %.2f | %s |\n", name, variants[i].name,
                        m[std::size_t(i)].resolve,
                        m[std::size_t(i)].compositor["volumeSamples"].get<double>() / rays,
                        m[std::size_t(i)].compositor["volumeSkippedSteps"].get<double>() / rays,
                        m[0].resolve / m[std::size_t(i)].resolve,
                        maxDiff == 0 ? "identical" : diff);
        }
    }
}

// ---- time per sample, A/B of shader folders -------------------------------------------------

// The volume of strata_bench_peer's analytic scene: a sum of five Gaussians with a ripple on
// [-1, 1]^3, n^3 floats.
std::shared_ptr<Volume> analyticVolume(int n, double rate, bool shading) {
    const double spacing = 2.0 / (n - 1);
    auto v = test::makeVolume(
        glm::ivec3(n), glm::dvec3(-1.0), glm::dvec3(spacing), [&](int i, int j, int k) {
            return bench::analyticField(glm::dvec3(-1.0) + spacing * glm::dvec3(i, j, k));
        });
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction = bench::analyticTransferFunction();
    style->samplingRate = rate;
    style->shading = shading;
    v->style = style;
    return v;
}

Camera analyticCamera() {
    Camera c;
    c.from = {0.0, -4.2, 1.3};
    c.to = {0.0, 0.0, 0.0};
    c.up = {0.0, 0.0, 1.0};
    c.fovY = 35.0;
    c.nearPlane = 0.1;
    c.farPlane = 100.0;
    return c;
}

// One renderer of the A/B: a shader folder searched first (STRATA_GLSL_DIR while it compiles;
// empty: the project's glsl/) and compositor properties.
struct ShaderVariant {
    std::string name, dir;
    std::vector<std::pair<std::string, Json>> properties;
};

// "NAME=DIR[,property=json]...", e.g. "noskip=,emptySpaceSkipping=false" or "new=/tmp/glsl".
ShaderVariant parseVariant(const std::string& spec) {
    ShaderVariant v;
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (std::size_t comma; (comma = spec.find(',', start)) != std::string::npos; start = comma + 1)
        parts.push_back(spec.substr(start, comma - start));
    parts.push_back(spec.substr(start));
    const std::size_t eq = parts[0].find('=');
    v.name = parts[0].substr(0, eq);
    v.dir = eq == std::string::npos ? "" : parts[0].substr(eq + 1);
    for (std::size_t i = 1; i < parts.size(); ++i) {
        const std::size_t e = parts[i].find('=');
        if (e == std::string::npos)
            throw Error("variant '" + spec + "': expected property=value, got '" + parts[i] + "'");
        v.properties.emplace_back(parts[i].substr(0, e), Json::parse(parts[i].substr(e + 1)));
    }
    return v;
}

// Every variant renders the same volume (no meshes) in its own network; frames take turns in a
// rotating order, so that the machine's load falls on all of them alike. Reports the median
// resolve time, the time per ray step (resolve / volumeSamples), the median of the per-frame
// ratios to the first variant, and the largest RGBA difference from the first variant's image.
void perSample(const Options& o) {
    std::vector<ShaderVariant> variants;
    for (const std::string& spec : o.variants)
        variants.push_back(parseVariant(spec));
    if (variants.empty())
        variants.push_back({"current", "", {}});
    const char* saved = std::getenv("STRATA_GLSL_DIR");
    const std::string savedDir = saved ? saved : "";
    for (const std::string& scene : o.scenes) {
        std::shared_ptr<Volume> volume;
        Camera camera;
        if (scene == "analytic") {
            volume = analyticVolume(128, o.rate, o.shading);
            camera = analyticCamera();
        } else if (scene == "carotid") {
            auto style = vesselStyle();
            style->samplingRate = o.rate;
            style->shading = o.shading;
            volume = carotid(style);
            camera = carotidCamera();
        } else {
            throw Error("unknown scene '" + scene + "' (analytic or carotid)");
        }
        std::printf(
            "\n### Time per ray step: %s, %g samples per voxel, shading %s, volume only\n\n",
            scene.c_str(), o.rate, o.shading ? "on" : "off");
        std::printf(
            "| size | variant | resolve ms | steps per ray | ns per step | time vs %s | max "
            "RGBA diff |\n",
            variants[0].name.c_str());
        std::printf("|---|---|---|---|---|---|---|\n");
        for (int size : o.sizes) {
            std::vector<std::unique_ptr<Variants>> nets;
            for (const ShaderVariant& sv : variants) {
                if (sv.dir.empty()) {
                    if (savedDir.empty())
                        unsetenv("STRATA_GLSL_DIR");
                    else
                        setenv("STRATA_GLSL_DIR", savedDir.c_str(), 1);
                } else {
                    setenv("STRATA_GLSL_DIR", sv.dir.c_str(), 1);
                }
                auto v = std::make_unique<Variants>(1);
                v->collect().size().set({size, size});
                v->collect().camera().set(camera);
                v->setVolume(volume);
                v->castVolume(0);
                for (const auto& [name, value] : sv.properties)
                    v->set(0, name.c_str(), value);
                for (int w = 0; w < 2; ++w)
                    v->frame();  // compiles with this variant's folder
                nets.push_back(std::move(v));
            }
            if (savedDir.empty())
                unsetenv("STRATA_GLSL_DIR");
            else
                setenv("STRATA_GLSL_DIR", savedDir.c_str(), 1);
            const std::size_t n = nets.size();
            std::vector<std::vector<double>> times(n), ratios(n);
            for (int f = 0; f < o.frames; ++f) {
                std::vector<double> t(n);
                for (std::size_t k = 0; k < n; ++k) {
                    const std::size_t i = (k + std::size_t(f)) % n;
                    t[i] = nets[i]->frame()[0];
                }
                for (std::size_t i = 0; i < n; ++i) {
                    times[i].push_back(t[i]);
                    ratios[i].push_back(t[i] / t[0]);
                }
            }
            const Image& reference = nets[0]->image(0);
            for (std::size_t i = 0; i < n; ++i) {
                const Json stats = nets[i]->compose(0).statistics();
                const double samples = stats["volumeSamples"].get<double>();
                const double rays = stats["volumeRays"].get<double>();
                const Image& image = nets[i]->image(0);
                double maxDiff = 0;
                for (std::size_t p = 0; p < image.color.size(); ++p)
                    for (int c = 0; c < 4; ++c)
                        maxDiff = std::max(
                            maxDiff, double(std::abs(image.color[p][c] - reference.color[p][c])));
                const double ms = median(times[i]);
                std::printf("| %d^2 | %s | %.1f | %.1f | %.1f | %.3f | %.2g |\n", size,
                            variants[i].name.c_str(), ms, samples / rays, 1e6 * ms / samples,
                            median(ratios[i]), maxDiff);
                std::fflush(stdout);
            }
        }
    }
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    bench::Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc) {
            o.frames = std::atoi(argv[++i]);
        } else if (a == "--svg" && i + 1 < argc) {
            o.svgDir = argv[++i];
        } else if (a == "--only" && i + 1 < argc) {
            o.only = argv[++i];
        } else if (a == "--accuracy-size" && i + 1 < argc) {
            o.accuracySize = std::atoi(argv[++i]);
        } else if (a == "--variant" && i + 1 < argc) {
            o.variants.push_back(argv[++i]);
        } else if (a == "--scenes" && i + 1 < argc) {
            o.scenes = bench::splitList(argv[++i]);
        } else if (a == "--sizes" && i + 1 < argc) {
            o.sizes.clear();
            for (const std::string& s : bench::splitList(argv[++i]))
                o.sizes.push_back(std::atoi(s.c_str()));
        } else if (a == "--rate" && i + 1 < argc) {
            o.rate = std::atof(argv[++i]);
        } else if (a == "--shading" && i + 1 < argc) {
            o.shading = std::string(argv[++i]) == "on";
        } else {
            std::fprintf(stderr,
                         "usage: strata_bench_volume [--frames N] [--svg DIR] "
                         "[--only accuracy|performance|skipping|persample] [--accuracy-size S]\n"
                         "       persample: [--variant NAME=DIR[,property=json]...]... "
                         "[--scenes analytic,carotid] [--sizes 400,800] [--rate R] "
                         "[--shading on|off]\n");
            return 2;
        }
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);  // shader search path
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s; median of %d frames\n", info.renderer.c_str(),
                    info.version.c_str(), o.frames);
        if (o.only.empty() || o.only == "accuracy")
            bench::accuracy(o);
        if (o.only.empty() || o.only == "performance")
            bench::performance(o);
        if (o.only.empty() || o.only == "skipping")
            bench::skipping(o);
        if (o.only == "persample")
            bench::perSample(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_volume: %s\n", e.what());
        return 1;
    }
    return 0;
}
