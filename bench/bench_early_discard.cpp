// Early fragment discarding (issue 7, the paper's Table 2): median GPU frame time (capture +
// resolve) of a moving camera with discarding off and on, by image size, mesh opacity and
// margin, with the image error (RMSE, max) against the exact frame from the same camera.
//
//   strata_bench_early_discard [--frames N] [--shells] [WORKSPACE...]
//
// Without workspaces (or with --shells) it uses six nested spheres; with them, each workspace's first
// FragmentCollector camera is orbited and every MeshAppearance's opacity is set to the row's.

#include <cmath>
#include <cstdio>
#include <string>

#include "algorithm/primitives.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "../tests/gl/render_fixture.h"
#include "svg_plot.h"

namespace strata::bench {
namespace {

struct Scene {
    std::unique_ptr<Network> network = std::make_unique<Network>();
    Processor* collect = nullptr;
    Processor* compose = nullptr;
    std::vector<Processor*> appearances;
    std::vector<test::MeshInput*> inputs;  // synthetic scene only
    std::string name;
};

Scene shells() {
    Scene s;
    s.name = "six nested spheres";
    auto& collect = s.network->emplace<FragmentCollector>("collect");
    s.network->emplace<HybridCompositor>("compose");
    s.network->emplace<test::ImageCapture>("capture");
    s.network->connect("collect.fragments", "compose.fragments");
    s.network->connect("compose.image", "capture.image");
    for (int i = 0; i < 6; ++i) {
        auto& input = s.network->emplace<test::MeshInput>("m" + std::to_string(i));
        s.network->connect("m" + std::to_string(i) + ".mesh", "collect.meshes");
        s.inputs.push_back(&input);
    }
    Camera camera;
    camera.from = {0, -1, 6};
    collect.camera().set(camera);
    s.collect = &collect;
    s.compose = s.network->find("compose");
    return s;
}

void setShellOpacity(Scene& s, float opacity) {
    for (int i = 0; i < 6; ++i) {
        auto m = std::make_shared<Mesh>(uvSphere({0.25 * i, 0, 0}, 1.0 + 0.2 * i, 128, 64));
        m->color = {0.2f + 0.12f * i, 0.5f, 0.8f - 0.12f * i};
        m->opacity = opacity;
        s.inputs[std::size_t(i)]->set(m);
    }
}

Scene fromWorkspace(const std::string& file, const ProcessorFactory& factory) {
    Scene s;
    s.name = file;
    Workspace::load(*s.network, factory, file);
    for (const auto& p : s.network->processors()) {
        if (!s.collect && p->info().identifier == "FragmentCollector") s.collect = p.get();
        if (!s.compose && p->info().identifier == "HybridCompositor") s.compose = p.get();
        if (p->info().identifier == "MeshAppearance") s.appearances.push_back(p.get());
    }
    if (!s.collect || !s.compose) throw Error(file + ": needs a FragmentCollector and a HybridCompositor");
    return s;
}

struct Result {
    double ms = 0, rmse = 0, maxError = 0, discarded = 0;
};

// Orbits `frames` steps of 2 degrees; with `discard` the collector discards while moving.
Result measure(Scene& s, int frames, bool discard, double margin) {
    auto* camera = static_cast<CameraProperty*>(s.collect->property("camera"));
    const Camera start = camera->get();
    s.collect->property("earlyDiscard")->setJson(discard, "");
    s.collect->property("discardMargin")->setJson(margin, "");
    s.collect->property("cameraMoving")->setJson(false, "");
    const ExecutionPlan plan = s.network->compile({s.compose->identifier()});
    // Warm-up: shader variants, buffer growth; then the still frame the motion starts from.
    for (int w = 0; w < 3; ++w) {
        s.collect->invalidate(InvalidationLevel::Output);
        plan.run();
    }
    s.collect->property("cameraMoving")->setJson(true, "");
    auto* imagePort = static_cast<const ImageOutport*>(s.compose->outport("image"));
    std::vector<double> times;
    std::vector<std::vector<glm::vec4>> images;
    Result r;
    Camera c = start;
    for (int f = 0; f < frames; ++f) {
        c.orbit(2.0, 0.0);
        camera->set(c);
        plan.run();
        double ms = 0;
        for (Processor* p : {s.collect, s.compose}) {
            const Json st = p->statistics();
            for (auto it = st["gpuMilliseconds"].begin(); it != st["gpuMilliseconds"].end(); ++it) {
                ms += it.value().get<double>();
            }
        }
        times.push_back(ms);
        images.push_back(imagePort->getData()->color);
        r.discarded += s.collect->statistics().value("discardedFragments", 0.0) / frames;
    }
    r.ms = median(times);
    if (discard) {
        // The exact frames from the same cameras, discarding off.
        s.collect->property("earlyDiscard")->setJson(false, "");
        c = start;
        double sum = 0, n = 0;
        for (int f = 0; f < frames; ++f) {
            c.orbit(2.0, 0.0);
            camera->set(c);
            plan.run();
            const auto& exact = imagePort->getData()->color;
            for (std::size_t i = 0; i < exact.size(); ++i) {
                for (int k = 0; k < 3; ++k) {
                    const double d = double(images[std::size_t(f)][i][k]) - double(exact[i][k]);
                    sum += d * d;
                    n += 1;
                    r.maxError = std::max(r.maxError, std::abs(d));
                }
            }
        }
        r.rmse = std::sqrt(sum / n);
    }
    camera->set(start);
    s.collect->property("cameraMoving")->setJson(false, "");
    return r;
}

void table2(Scene& s, int frames, bool synthetic) {
    std::printf("\n### Table 2: early fragment discarding, %s (median of %d moving frames, 2 degrees each)\n\n",
                s.name.c_str(), frames);
    std::printf("| size | opacity | EFD | margin | frame ms | speed-up | fragments discarded per frame | RMSE | max error | paper FPS |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    struct Row {
        int size;
        double opacity;
        bool efd;
        double margin;
        const char* paper;
    };
    const Row rows[] = {{400, 0.2, false, 0, "~30"},  {400, 0.2, true, 0.05, "~35"},
                        {400, 0.95, false, 0, "-"},   {400, 0.95, true, 0.0, "~44 (1.0)"},
                        {400, 0.95, true, 0.05, "~46 (1.0)"}, {400, 0.95, true, 0.10, "~43 (1.0)"},
                        {800, 0.2, false, 0, "~24"},  {800, 0.2, true, 0.05, "~32"},
                        {800, 0.95, false, 0, "-"},   {800, 0.95, true, 0.0, "~41 (1.0)"},
                        {800, 0.95, true, 0.05, "~40 (1.0)"}, {800, 0.95, true, 0.10, "~39 (1.0)"}};
    double baseline = 0;
    for (const Row& row : rows) {
        s.collect->property("size")->setJson(Json::array({row.size, row.size}), "");
        if (synthetic) {
            setShellOpacity(s, float(row.opacity));
        } else {
            for (Processor* a : s.appearances) a->property("opacity")->setJson(row.opacity, "");
        }
        const Result r = measure(s, frames, row.efd, row.margin);
        if (!row.efd) baseline = r.ms;
        std::printf("| %d² | %.2f | %s | %s | %.1f | %.2f | %.0f | %s | %s | %s |\n", row.size, row.opacity,
                    row.efd ? "yes" : "no", row.efd ? (std::to_string(int(row.margin * 100)) + " %").c_str() : "-",
                    r.ms, baseline / r.ms, r.discarded, row.efd ? std::to_string(r.rmse).substr(0, 7).c_str() : "-",
                    row.efd ? std::to_string(r.maxError).substr(0, 6).c_str() : "-", row.paper);
        std::fflush(stdout);
    }
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    int frames = 10;
    bool withShells = false;
    std::vector<std::string> workspaces;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc) {
            frames = std::atoi(argv[++i]);
        } else if (a == "--shells") {
            withShells = true;
        } else if (!a.empty() && a[0] != '-') {
            workspaces.push_back(a);
        } else {
            std::fprintf(stderr, "usage: strata_bench_early_discard [--frames N] [--shells] [WORKSPACE...]\n");
            return 2;
        }
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s\n", info.renderer.c_str(), info.version.c_str());
        if (workspaces.empty() || withShells) {
            bench::Scene s = bench::shells();
            bench::table2(s, frames, true);
        }
        for (const auto& file : workspaces) {
            bench::Scene s = bench::fromWorkspace(file, factory);
            bench::table2(s, frames, false);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_early_discard: %s\n", e.what());
        return 1;
    }
    return 0;
}
