// The paper's results reproduced (issue 7): Table 1 (A-buffer layouts) and Table 2 (early fragment
// discarding) on saved workspaces, next to the paper's numbers.
//
//   strata_bench_results [--frames N] [--sizes 400,800] [--only table1|table2] [--docs DIR]
//                        [--shells] [[--label NAME] [--set ID.PROPERTY=VALUE]... WORKSPACE]...
//
// --label and --set apply to the WORKSPACE that follows them, so one workspace can be measured in
// several variants. --shells adds six nested spheres made in code.
//
// Every frame time is the median over N frames of an orbiting camera (2 degrees a frame, after
// two still warm-up frames) of the GPU timer queries the FragmentCollector (capture) and the
// HybridCompositor (resolve: sort, ray casting, compositing) report. Ratios compare rows measured
// in the same run. Image errors are RMSE and max over linear premultiplied RGB.
//
// Table 1 stores every mesh as fragments (opaqueMeshes = fragments, as the paper did) and compares
// layered maxDepth 64/128, paged lists 8/2/1 and our linked list and counted layouts; the error is
// that of each row's last frame against the counted layout's (exact storage).
//
// Table 2 sets every MeshAppearance's opacity to the row's, orbits with cameraMoving on, and
// compares each discarding row's frames with its group's baseline (discarding off, same cameras).
// Opacity 1.0 rows store opaque meshes as fragments as the paper did; one more row shows our
// default, the depth pre-pass, which hides everything behind opaque surfaces in every frame.
// With --docs: DIR/results_<label>_table1.{png,svg}, DIR/results_<label>_table2.{png,svg} and
// DIR/results_<label>_efd.png (exact frame | discarding frame | difference x 10, 800^2).

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "algorithm/primitives.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "../tests/gl/render_fixture.h"
#include "plot.h"

namespace strata::bench {
namespace {

struct Options {
    int frames = 10;
    std::vector<int> sizes = {400, 800};
    std::string only, docsDir;
};

struct Scene {
    std::unique_ptr<Network> network = std::make_unique<Network>();
    Processor* collect = nullptr;
    Processor* compose = nullptr;
    std::vector<Processor*> appearances;
    std::vector<test::MeshInput*> inputs;  // synthetic scene only
    std::string label, description;
};

void set(Processor* p, const char* name, const Json& value) { p->property(name)->setJson(value, name); }

Scene shells() {
    Scene s;
    s.label = "shells";
    s.description = "six nested spheres (128 x 64 quads each)";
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

Scene fromWorkspace(const std::string& file, const std::string& label,
                    const std::vector<std::string>& assignments, const ProcessorFactory& factory) {
    Scene s;
    s.label = label.empty() ? std::filesystem::path(file).stem().string() : label;
    s.description = file;
    for (const auto& a : assignments) s.description += " --set " + a;
    Workspace::load(*s.network, factory, file);
    for (const auto& a : assignments) Workspace::applyAssignment(*s.network, a);
    for (const auto& p : s.network->processors()) {
        if (!s.collect && p->info().identifier == "FragmentCollector") s.collect = p.get();
        if (!s.compose && p->info().identifier == "HybridCompositor") s.compose = p.get();
        if (p->info().identifier == "MeshAppearance") s.appearances.push_back(p.get());
    }
    if (!s.collect || !s.compose) throw Error(file + ": needs a FragmentCollector and a HybridCompositor");
    return s;
}

// Mesh opacity of every appearance (workspaces) or every sphere (shells); < 0 leaves the
// workspace's own opacities.
void setOpacity(Scene& s, double opacity) {
    if (opacity < 0) return;
    if (!s.inputs.empty()) {
        for (int i = 0; i < 6; ++i) {
            auto m = std::make_shared<Mesh>(uvSphere({0.25 * i, 0, 0}, 1.0 + 0.2 * i, 128, 64));
            m->color = {0.2f + 0.12f * i, 0.5f, 0.8f - 0.12f * i};
            m->opacity = float(opacity);
            s.inputs[std::size_t(i)]->set(m);
        }
        return;
    }
    for (Processor* a : s.appearances) set(a, "opacity", opacity);
}

double gpuMs(const Processor* p) {
    double ms = 0;
    const Json st = p->statistics();
    if (!st.contains("gpuMilliseconds")) return 0;
    for (auto it = st["gpuMilliseconds"].begin(); it != st["gpuMilliseconds"].end(); ++it) {
        ms += it.value().get<double>();
    }
    return ms;
}

struct Run {
    double captureMs = 0, resolveMs = 0, ms = 0;  // medians
    double discarded = 0, fragments = 0, depthComplexity = 0;  // means per frame
    std::vector<std::vector<glm::vec4>> images;  // every frame (or only the last)
};

// Two still warm-up frames (shader variants, buffer growth, the depths discarding starts from),
// then `frames` frames orbiting 2 degrees each, with cameraMoving on when `moving`.
Run orbit(Scene& s, int frames, bool moving, bool keepAll) {
    auto* camera = static_cast<CameraProperty*>(s.collect->property("camera"));
    const Camera start = camera->get();
    set(s.collect, "cameraMoving", false);
    const ExecutionPlan plan = s.network->compile({s.compose->identifier()});
    for (int w = 0; w < 2; ++w) {
        s.collect->invalidate(InvalidationLevel::Output);
        plan.run();
    }
    set(s.collect, "cameraMoving", moving);
    auto* imagePort = static_cast<const ImageOutport*>(s.compose->outport("image"));
    std::vector<double> capture, resolve, total;
    Run r;
    Camera c = start;
    for (int f = 0; f < frames; ++f) {
        c.orbit(2.0, 0.0);
        camera->set(c);
        plan.run();
        capture.push_back(gpuMs(s.collect));
        resolve.push_back(gpuMs(s.compose));
        total.push_back(capture.back() + resolve.back());
        const Json cs = s.collect->statistics(), rs = s.compose->statistics();
        r.discarded += cs.value("discardedFragments", 0.0) / frames;
        r.fragments += rs.value("fragments", 0.0) / frames;
        r.depthComplexity += rs.value("meanDepthComplexityCovered", 0.0) / frames;
        if (keepAll || f + 1 == frames) r.images.push_back(imagePort->getData()->color);
    }
    r.captureMs = median(capture);
    r.resolveMs = median(resolve);
    r.ms = median(total);
    camera->set(start);
    set(s.collect, "cameraMoving", false);
    return r;
}

struct ImageError {
    double rmse = 0, max = 0;
};

ImageError compare(const std::vector<std::vector<glm::vec4>>& a, const std::vector<std::vector<glm::vec4>>& b) {
    double sum = 0, n = 0;
    ImageError e;
    for (std::size_t f = 0; f < std::min(a.size(), b.size()); ++f) {
        for (std::size_t i = 0; i < std::min(a[f].size(), b[f].size()); ++i) {
            for (int k = 0; k < 3; ++k) {
                const double d = double(a[f][i][k]) - double(b[f][i][k]);
                sum += d * d;
                n += 1;
                e.max = std::max(e.max, std::abs(d));
            }
        }
    }
    e.rmse = n > 0 ? std::sqrt(sum / n) : 0;
    return e;
}

std::string fmt(const char* format, double v) {
    char s[64];
    std::snprintf(s, sizeof s, format, v);
    return s;
}

// ---- Table 1 -----------------------------------------------------------------------------

void table1(Scene& s, const Options& o, int size) {
    struct Row {
        const char* layout;
        int maxDepth, pageSize;
        double paperFps;  // 0: not in the paper
        const char* paperName;
    };
    const Row rows[] = {{"layered", 64, 8, 22, "Texture Based, 64"},
                        {"layered", 128, 8, 18, "Texture Based, 128"},
                        {"pagedList", 64, 8, 18, "Linked Lists, 64, page 8"},
                        {"pagedList", 128, 8, 16, "Linked Lists, 128, page 8"},
                        {"pagedList", 128, 2, 15, "Linked Lists, 128, page 2"},
                        {"pagedList", 128, 1, 14, "Linked Lists, 128, page 1"},
                        {"linkedList", 128, 1, 0, "-"},
                        {"counted", 128, 1, 0, "-"}};
    set(s.collect, "size", Json::array({size, size}));
    set(s.collect, "opaqueMeshes", "fragments");
    set(s.collect, "earlyDiscard", false);
    std::vector<Run> runs;
    for (const Row& row : rows) {
        set(s.collect, "layout", row.layout);
        set(s.collect, "maxDepth", row.maxDepth);
        set(s.collect, "pageSize", row.pageSize);
        set(s.compose, "maxFragments", row.maxDepth);
        runs.push_back(orbit(s, o.frames, false, false));
        std::fprintf(stderr, "  table 1 %s: %s %d/%d: %.1f ms\n", s.label.c_str(), row.layout, row.maxDepth,
                     row.pageSize, runs.back().ms);
    }
    set(s.collect, "layout", "pagedList");
    set(s.collect, "maxDepth", 64);
    set(s.collect, "pageSize", 8);
    set(s.compose, "maxFragments", 128);
    set(s.collect, "opaqueMeshes", "prePass");

    std::printf("\n#### Table 1, %s, %d x %d: %.1f fragments per covered pixel\n\n", s.label.c_str(), size, size,
                runs.back().depthComplexity);
    std::printf("| layout | max depth | page | capture ms | resolve ms | frame ms | speed vs row 1 | "
                "paper (FPS) | paper speed vs row 1 | max error vs counted |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    Series ours{"Strata (llvmpipe)", {}, {}}, paper{"paper (GTX 580)", {}, {}};
    for (std::size_t i = 0; i < runs.size(); ++i) {
        const Row& row = rows[i];
        const Run& r = runs[i];
        const ImageError e = compare(r.images, runs.back().images);
        const bool list = std::string(row.layout) != "layered";
        std::printf("| %s | %d | %s | %.1f | %.1f | %.1f | %.2f | %s | %s | %s |\n", row.layout, row.maxDepth,
                    list && std::string(row.layout) == "pagedList" ? std::to_string(row.pageSize).c_str() : "-",
                    r.captureMs, r.resolveMs, r.ms, runs[0].ms / r.ms,
                    row.paperFps > 0 ? (fmt("~%.0f", row.paperFps) + " (" + row.paperName + ")").c_str() : "-",
                    row.paperFps > 0 ? fmt("%.2f", row.paperFps / rows[0].paperFps).c_str() : "-",
                    fmt("%.2g", e.max).c_str());
        ours.x.push_back(double(i + 1));
        ours.y.push_back(runs[0].ms / r.ms);
        if (row.paperFps > 0) {
            paper.x.push_back(double(i + 1));
            paper.y.push_back(row.paperFps / rows[0].paperFps);
        }
    }
    std::fflush(stdout);
    if (!o.docsDir.empty()) {
        writePlots(o.docsDir + "/results_" + s.label + "_table1", {ours, paper},
                   {"Table 1, " + s.label + " " + std::to_string(size) + "^2: speed relative to row 1",
                    "row (1-2 layered 64/128, 3-6 paged 8/8/2/1, 7 linked, 8 counted)", "speed vs row 1"});
    }
}

// ---- Table 2 -----------------------------------------------------------------------------

void writeEfdImage(const std::string& path, int size, const std::vector<glm::vec4>& exact,
                   const std::vector<glm::vec4>& efd) {
    // Half resolution, three panels: exact | discarding | |difference| x 10.
    const int h = size / 2, w = 3 * h;
    Image out(w, h);
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < h; ++x) {
            glm::vec4 a(0), b(0);
            for (int dy = 0; dy < 2; ++dy) {
                for (int dx = 0; dx < 2; ++dx) {
                    const std::size_t i = std::size_t(2 * y + dy) * std::size_t(size) + std::size_t(2 * x + dx);
                    a += exact[i] * 0.25f;
                    b += efd[i] * 0.25f;
                }
            }
            const float d = std::min(1.0f, 10.0f * glm::length(glm::vec3(a - b)) / std::sqrt(3.0f));
            out.at(x, y) = glm::vec4(glm::vec3(a), 1.0f);
            out.at(x + h, y) = glm::vec4(glm::vec3(b), 1.0f);
            out.at(x + 2 * h, y) = glm::vec4(d, d, d, 1.0f);
        }
    }
    writeImage(out, path, ImageFormat::Png, "strata_bench_results");
}

void table2(Scene& s, const Options& o) {
    struct Row {
        int size;
        double opacity;
        bool efd;
        double margin;
        const char* opaque;  // opaqueMeshes
        double paperFps;     // 0: not in the paper
    };
    std::vector<Row> rows;
    const double paper[2][5] = {{30, 35, 44, 46, 43}, {24, 32, 41, 40, 39}};
    for (int size : o.sizes) {
        const int p = size == 400 ? 0 : size == 800 ? 1 : -1;
        auto fps = [&](int k) { return p < 0 ? 0.0 : paper[p][k]; };
        rows.push_back({size, 0.2, false, 0, "fragments", fps(0)});
        rows.push_back({size, 0.2, true, 0.05, "fragments", fps(1)});
        rows.push_back({size, 1.0, false, 0, "fragments", 0});
        rows.push_back({size, 1.0, true, 0.0, "fragments", fps(2)});
        rows.push_back({size, 1.0, true, 0.05, "fragments", fps(3)});
        rows.push_back({size, 1.0, true, 0.10, "fragments", fps(4)});
        rows.push_back({size, 1.0, false, 0, "prePass", 0});
    }
    std::printf("\n#### Table 2, %s (%s)\n\n", s.label.c_str(), s.description.c_str());
    std::printf("| size | opacity | opaque meshes | EFD | margin | fragments per covered pixel | capture ms | "
                "resolve ms | frame ms | speed-up | discarded per frame | RMSE | max error | paper FPS | "
                "paper speed-up |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    Run baseline;
    double paperBaseline = 0;
    std::map<std::string, Series> speedups;
    for (const Row& row : rows) {
        set(s.collect, "size", Json::array({row.size, row.size}));
        set(s.collect, "opaqueMeshes", row.opaque);
        set(s.collect, "earlyDiscard", row.efd);
        set(s.collect, "discardMargin", row.margin);
        setOpacity(s, row.opacity);
        Run r = orbit(s, o.frames, row.efd, true);
        const bool isBaseline = !row.efd && std::string(row.opaque) == "fragments";
        ImageError e;
        if (isBaseline) {
            baseline = std::move(r);
            // The paper has no opacity-1 row without discarding: its speed-ups are against
            // the opacity-0.2 row without discarding at the same size.
            if (row.paperFps > 0) paperBaseline = row.paperFps;
        } else {
            e = compare(r.images, baseline.images);
        }
        const Run& shown = isBaseline ? baseline : r;
        std::fprintf(stderr, "  table 2 %s: %d %.1f %s %s %.2f: %.1f ms\n", s.label.c_str(), row.size, row.opacity,
                     row.opaque, row.efd ? "efd" : "-", row.margin, shown.ms);
        const bool paperRow = row.paperFps > 0;
        std::printf("| %d² | %.1f | %s | %s | %s | %.1f | %.1f | %.1f | %.1f | %.2f | %.0f | %s | %s | %s | %s |\n",
                    row.size, row.opacity, row.opaque, row.efd ? "yes" : "no",
                    row.efd ? fmt("%.0f %%", row.margin * 100).c_str() : "-", shown.depthComplexity,
                    shown.captureMs, shown.resolveMs, shown.ms, baseline.ms / shown.ms, shown.discarded,
                    isBaseline ? "-" : fmt("%.5f", e.rmse).c_str(), isBaseline ? "-" : fmt("%.4f", e.max).c_str(),
                    paperRow ? fmt("~%.0f", row.paperFps).c_str() : "-",
                    paperRow && paperBaseline > 0 ? fmt("%.2f", row.paperFps / paperBaseline).c_str() : "-");
        std::fflush(stdout);
        if (row.efd) {
            auto& series = speedups[std::to_string(row.size) + "^2, opacity " + fmt("%.1f", row.opacity)];
            series.name = std::to_string(row.size) + "^2, opacity " + fmt("%.1f", row.opacity);
            series.x.push_back(row.margin * 100);
            series.y.push_back(baseline.ms / r.ms);
        }
        if (!o.docsDir.empty() && row.efd && row.size == 800 && row.opacity >= 1.0 && row.margin == 0.05) {
            writeEfdImage(o.docsDir + "/results_" + s.label + "_efd.png", row.size, baseline.images.back(),
                          r.images.back());
        }
    }
    set(s.collect, "opaqueMeshes", "prePass");
    set(s.collect, "earlyDiscard", false);
    if (!o.docsDir.empty()) {
        std::vector<Series> series;
        for (auto& [name, sr] : speedups) series.push_back(sr);
        writePlots(o.docsDir + "/results_" + s.label + "_table2", series,
                   {"Table 2, " + s.label + ": early fragment discarding", "margin (%)",
                    "speed-up vs discarding off"});
    }
}

std::vector<int> parseSizes(const std::string& text) {
    std::vector<int> sizes;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const int v = std::atoi(item.c_str());
        if (v < 16 || v > 4096) throw UsageError("--sizes: '" + item + "' is not a size from 16 to 4096");
        sizes.push_back(v);
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return sizes;
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    bench::Options o;
    bool withShells = false;
    struct Job {
        std::string file, label;
        std::vector<std::string> assignments;
    };
    std::vector<Job> jobs;
    Job next;
    const char* usage =
        "usage: strata_bench_results [--frames N] [--sizes 400,800] [--only table1|table2] [--docs DIR]\n"
        "                            [--shells] [[--label NAME] [--set ID.PROPERTY=VALUE]... WORKSPACE]...\n";
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc) throw UsageError(a + ": needs a value");
                return argv[++i];
            };
            if (a == "--frames") {
                o.frames = std::max(1, std::atoi(value().c_str()));
            } else if (a == "--sizes") {
                o.sizes = bench::parseSizes(value());
            } else if (a == "--only") {
                o.only = value();
                if (o.only != "table1" && o.only != "table2") throw UsageError("--only: expected table1 or table2");
            } else if (a == "--docs") {
                o.docsDir = value();
            } else if (a == "--shells") {
                withShells = true;
            } else if (a == "--label") {
                next.label = value();
            } else if (a == "--set") {
                next.assignments.push_back(value());
            } else if (!a.empty() && a[0] != '-') {
                next.file = a;
                jobs.push_back(next);
                next = Job{};
            } else {
                throw UsageError("unknown option '" + a + "'");
            }
        }
        if (!next.label.empty() || !next.assignments.empty()) throw UsageError("--label/--set without a WORKSPACE after them");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_results: %s\n%s", e.what(), usage);
        return 2;
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s; %d frames a row\n", info.renderer.c_str(), info.version.c_str(), o.frames);
        auto runScene = [&](bench::Scene& s) {
            if (o.only.empty() || o.only == "table1") bench::table1(s, o, o.sizes.back());
            if (o.only.empty() || o.only == "table2") bench::table2(s, o);
        };
        if (jobs.empty() || withShells) {
            bench::Scene s = bench::shells();
            bench::setOpacity(s, 0.6);
            runScene(s);
        }
        for (const auto& job : jobs) {
            bench::Scene s = bench::fromWorkspace(job.file, job.label, job.assignments, factory);
            runScene(s);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_results: %s\n", e.what());
        return 1;
    }
    return 0;
}
