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
// HybridCompositor (resolve: sort, ray casting, compositing) report. The rows of a table (or of a
// group in Table 2) are measured together: each row has its own copy of the scene, and frame
// after frame every row renders the same camera, in a rotating order, so that ratios between rows
// do not depend on how loaded the machine was while one of them ran. Image errors are RMSE and
// max over linear premultiplied RGB, over all N frames.
//
// Table 1 stores every mesh as fragments (opaqueMeshes = fragments, as the paper did) and compares
// layered maxDepth 64/128, paged lists 8/2/1 and our linked list and counted layouts; the error is
// that against the counted layout's frames (exact storage).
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
#include <functional>
#include <map>
#include <string>

#include "../tests/gl/render_fixture.h"
#include "algorithm/primitives.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"
#include "plot.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"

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

void set(Processor* p, const char* name, const Json& value) {
    p->property(name)->setJson(value, name);
}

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
    for (const auto& a : assignments)
        s.description += " --set " + a;
    Workspace::load(*s.network, factory, file);
    for (const auto& a : assignments)
        Workspace::applyAssignment(*s.network, a);
    for (const auto& p : s.network->processors()) {
        if (!s.collect && p->info().identifier == "FragmentCollector")
            s.collect = p.get();
        if (!s.compose && p->info().identifier == "HybridCompositor")
            s.compose = p.get();
        if (p->info().identifier == "MeshAppearance")
            s.appearances.push_back(p.get());
    }
    if (!s.collect || !s.compose)
        throw Error(file + ": needs a FragmentCollector and a HybridCompositor");
    s.compose->outport("image")->setReadOutside(true);  // the image error reads it
    return s;
}

// Mesh opacity of every appearance (workspaces) or every sphere (shells).
void setOpacity(Scene& s, double opacity) {
    if (!s.inputs.empty()) {
        for (int i = 0; i < 6; ++i) {
            auto m = std::make_shared<Mesh>(uvSphere({0.25 * i, 0, 0}, 1.0 + 0.2 * i, 128, 64));
            m->color = {0.2f + 0.12f * i, 0.5f, 0.8f - 0.12f * i};
            m->opacity = float(opacity);
            s.inputs[std::size_t(i)]->set(m);
        }
        return;
    }
    for (Processor* a : s.appearances)
        set(a, "opacity", opacity);
}

struct Run {
    double captureMs = 0, resolveMs = 0, ms = 0;  // medians
    double discarded = 0, depthComplexity = 0;    // means per frame
    double rmse = 0, maxError = 0;                // against the reference row's frames
};

// Renders the rows of one group in lockstep: each row has its own copy of the scene; every frame
// each row renders the same camera (orbited 2 degrees a frame, after two still warm-up frames
// for shader variants, buffer growth and the depths discarding starts from), the rows taking
// turns in a rotating order, so that the machine's load falls on all of them alike. `moving`
// rows render with cameraMoving on. Errors compare each row's frames with row `reference`'s.
// With `lastImages`, keeps every row's last frame.
std::vector<Run> orbitTogether(std::vector<Scene>& rows, const std::vector<bool>& moving,
                               int frames, std::size_t reference,
                               std::vector<std::vector<glm::vec4>>* lastImages = nullptr) {
    const std::size_t n = rows.size();
    std::vector<std::unique_ptr<ExecutionPlan>> plans;
    std::vector<Camera> starts;
    for (std::size_t r = 0; r < n; ++r) {
        Scene& s = rows[r];
        set(s.collect, "cameraMoving", false);
        plans.push_back(
            std::make_unique<ExecutionPlan>(s.network->compile({s.compose->identifier()})));
        starts.push_back(static_cast<CameraProperty*>(s.collect->property("camera"))->get());
        for (int w = 0; w < 2; ++w) {
            s.collect->invalidate(InvalidationLevel::Output);
            plans[r]->run();
        }
        set(s.collect, "cameraMoving", bool(moving[r]));
    }
    std::vector<std::vector<double>> capture(n), resolve(n), total(n);
    std::vector<double> squares(n, 0.0), samples(n, 0.0);
    std::vector<Run> runs(n);
    for (int f = 0; f < frames; ++f) {
        for (std::size_t k = 0; k < n; ++k) {
            const std::size_t r = (k + std::size_t(f)) % n;
            Scene& s = rows[r];
            Camera c = starts[r];
            c.orbit(2.0 * (f + 1), 0.0);
            static_cast<CameraProperty*>(s.collect->property("camera"))->set(c);
            plans[r]->run();
            capture[r].push_back(totalGpuMilliseconds(s.collect->statistics()));
            resolve[r].push_back(totalGpuMilliseconds(s.compose->statistics()));
            total[r].push_back(capture[r].back() + resolve[r].back());
            const Json cs = s.collect->statistics(), rs = s.compose->statistics();
            runs[r].discarded += cs.value("discardedFragments", 0.0) / frames;
            runs[r].depthComplexity += rs.value("meanDepthComplexityCovered", 0.0) / frames;
        }
        auto image = [&](std::size_t r) -> const std::vector<glm::vec4>& {
            return static_cast<const ImageOutport*>(rows[r].compose->outport("image"))
                ->getData()
                ->color;
        };
        const auto& exact = image(reference);
        for (std::size_t r = 0; r < n; ++r) {
            const auto& mine = image(r);
            for (std::size_t i = 0; i < std::min(mine.size(), exact.size()); ++i) {
                for (int c = 0; c < 3; ++c) {
                    const double d = double(mine[i][c]) - double(exact[i][c]);
                    squares[r] += d * d;
                    samples[r] += 1;
                    runs[r].maxError = std::max(runs[r].maxError, std::abs(d));
                }
            }
            if (lastImages && f + 1 == frames)
                lastImages->push_back(mine);
        }
    }
    for (std::size_t r = 0; r < n; ++r) {
        runs[r].captureMs = median(capture[r]);
        runs[r].resolveMs = median(resolve[r]);
        runs[r].ms = median(total[r]);
        runs[r].rmse = samples[r] > 0 ? std::sqrt(squares[r] / samples[r]) : 0.0;
    }
    return runs;
}

std::string fmt(const char* format, double v) {
    char s[64];
    std::snprintf(s, sizeof s, format, v);
    return s;
}

// ---- Table 1 -----------------------------------------------------------------------------

using SceneMaker = std::function<Scene()>;

void table1(const SceneMaker& make, const Options& o, int size) {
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
    const std::size_t n = std::size(rows);
    std::vector<Scene> scenes;
    for (const Row& row : rows) {
        Scene s = make();
        set(s.collect, "size", Json::array({size, size}));
        set(s.collect, "opaqueMeshes", "fragments");
        set(s.collect, "layout", row.layout);
        set(s.collect, "maxDepth", row.maxDepth);
        set(s.collect, "pageSize", row.pageSize);
        set(s.compose, "maxFragments", row.maxDepth);
        scenes.push_back(std::move(s));
    }
    const std::string label = scenes[0].label;
    std::fprintf(stderr, "  table 1 %s at %d^2 ...\n", label.c_str(), size);
    const std::vector<Run> runs =
        orbitTogether(scenes, std::vector<bool>(n, false), o.frames, n - 1);

    std::printf("\n#### Table 1, %s, %d x %d: %.1f fragments per covered pixel\n\n", label.c_str(),
                size, size, runs.back().depthComplexity);
    std::printf(
        "| layout | max depth | page | capture ms | resolve ms | frame ms | speed vs row 1 | "
        "paper (FPS) | paper speed vs row 1 | max error vs counted |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    Series ours{"Strata (llvmpipe)", {}, {}}, paper{"paper (GTX 580)", {}, {}};
    for (std::size_t i = 0; i < n; ++i) {
        const Row& row = rows[i];
        const Run& r = runs[i];
        std::printf(
            "| %s | %d | %s | %.1f | %.1f | %.1f | %.2f | %s | %s | %s |\n", row.layout,
            row.maxDepth,
            std::string(row.layout) == "pagedList" ? std::to_string(row.pageSize).c_str() : "-",
            r.captureMs, r.resolveMs, r.ms, runs[0].ms / r.ms,
            row.paperFps > 0 ? (fmt("~%.0f", row.paperFps) + " (" + row.paperName + ")").c_str()
                             : "-",
            row.paperFps > 0 ? fmt("%.2f", row.paperFps / rows[0].paperFps).c_str() : "-",
            fmt("%.2g", r.maxError).c_str());
        ours.x.push_back(double(i + 1));
        ours.y.push_back(runs[0].ms / r.ms);
        if (row.paperFps > 0) {
            paper.x.push_back(double(i + 1));
            paper.y.push_back(row.paperFps / rows[0].paperFps);
        }
    }
    std::fflush(stdout);
    if (!o.docsDir.empty()) {
        writePlots(
            o.docsDir + "/results_" + label + "_table1", {ours, paper},
            {"Table 1, " + label + " " + std::to_string(size) + "^2: speed relative to row 1",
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
                    const std::size_t i =
                        std::size_t(2 * y + dy) * std::size_t(size) + std::size_t(2 * x + dx);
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

void table2(const SceneMaker& make, const Options& o) {
    struct Row {
        double opacity;
        bool efd;
        double margin;
        const char* opaque;  // opaqueMeshes
        int paperColumn;     // index into the paper's row for this size, -1: not in the paper
    };
    // Two groups per size; the first row of each is its baseline (discarding off), whose frames
    // are the exact ones. The paper has no opacity-1 row without discarding: its speed-ups are
    // against its opacity-0.2 row without discarding at the same size.
    const std::vector<std::vector<Row>> groups = {
        {{0.2, false, 0, "fragments", 0}, {0.2, true, 0.05, "fragments", 1}},
        {{1.0, false, 0, "fragments", -1},
         {1.0, true, 0.0, "fragments", 2},
         {1.0, true, 0.05, "fragments", 3},
         {1.0, true, 0.10, "fragments", 4},
         {1.0, false, 0, "prePass", -1}}};
    const double paperFps[2][5] = {{30, 35, 44, 46, 43}, {24, 32, 41, 40, 39}};
    std::string label, description;
    std::map<std::string, Series> speedups;
    bool header = false;
    for (int size : o.sizes) {
        const int p = size == 400 ? 0 : size == 800 ? 1 : -1;
        for (const auto& group : groups) {
            std::vector<Scene> scenes;
            std::vector<bool> moving;
            for (const Row& row : group) {
                Scene s = make();
                set(s.collect, "size", Json::array({size, size}));
                set(s.collect, "opaqueMeshes", row.opaque);
                set(s.collect, "earlyDiscard", row.efd);
                set(s.collect, "discardMargin", row.margin);
                setOpacity(s, row.opacity);
                scenes.push_back(std::move(s));
                moving.push_back(row.efd);
            }
            label = scenes[0].label;
            description = scenes[0].description;
            if (!header) {
                std::printf("\n#### Table 2, %s (%s)\n\n", label.c_str(), description.c_str());
                std::printf(
                    "| size | opacity | opaque meshes | EFD | margin | fragments per covered pixel "
                    "| "
                    "capture ms | resolve ms | frame ms | speed-up | discarded per frame | RMSE | "
                    "max error | paper FPS | paper speed-up |\n");
                std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
                header = true;
            }
            std::fprintf(stderr, "  table 2 %s at %d^2, opacity %.1f ...\n", label.c_str(), size,
                         group[0].opacity);
            std::vector<std::vector<glm::vec4>> last;
            const std::vector<Run> runs = orbitTogether(scenes, moving, o.frames, 0, &last);
            for (std::size_t i = 0; i < group.size(); ++i) {
                const Row& row = group[i];
                const Run& r = runs[i];
                const bool paperRow = p >= 0 && row.paperColumn >= 0;
                const double paperBase = p >= 0 ? paperFps[p][0] : 0;
                std::printf(
                    "| %d² | %.1f | %s | %s | %s | %.1f | %.1f | %.1f | %.1f | %.2f | %.0f | %s | "
                    "%s | %s | %s |\n",
                    size, row.opacity, row.opaque, row.efd ? "yes" : "no",
                    row.efd ? fmt("%.0f %%", row.margin * 100).c_str() : "-", r.depthComplexity,
                    r.captureMs, r.resolveMs, r.ms, runs[0].ms / r.ms, r.discarded,
                    i == 0 ? "-" : fmt("%.5f", r.rmse).c_str(),
                    i == 0 ? "-" : fmt("%.4f", r.maxError).c_str(),
                    paperRow ? fmt("~%.0f", paperFps[p][row.paperColumn]).c_str() : "-",
                    paperRow ? fmt("%.2f", paperFps[p][row.paperColumn] / paperBase).c_str() : "-");
                if (row.efd) {
                    const std::string name =
                        std::to_string(size) + "^2, opacity " + fmt("%.1f", row.opacity);
                    speedups[name].name = name;
                    speedups[name].x.push_back(row.margin * 100);
                    speedups[name].y.push_back(runs[0].ms / r.ms);
                }
                if (!o.docsDir.empty() && row.efd && size == o.sizes.back() && row.opacity >= 1.0 &&
                    row.margin == 0.05) {
                    writeEfdImage(o.docsDir + "/results_" + label + "_efd.png", size, last[0],
                                  last[i]);
                }
            }
            std::fflush(stdout);
        }
    }
    if (!o.docsDir.empty()) {
        std::vector<Series> series;
        for (auto& [name, sr] : speedups)
            series.push_back(sr);
        writePlots(o.docsDir + "/results_" + label + "_table2", series,
                   {"Table 2, " + label + ": early fragment discarding", "margin (%)",
                    "speed-up vs discarding off"});
    }
}

std::vector<int> parseSizes(const std::string& text) {
    std::vector<int> sizes;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::string item =
            text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        const int v = std::atoi(item.c_str());
        if (v < 16 || v > 4096)
            throw UsageError("--sizes: '" + item + "' is not a size from 16 to 4096");
        sizes.push_back(v);
        if (comma == std::string::npos)
            break;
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
        "usage: strata_bench_results [--frames N] [--sizes 400,800] [--only table1|table2] [--docs "
        "DIR]\n"
        "                            [--shells] [[--label NAME] [--set ID.PROPERTY=VALUE]... "
        "WORKSPACE]...\n";
    try {
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto value = [&]() -> std::string {
                if (i + 1 >= argc)
                    throw UsageError(a + ": needs a value");
                return argv[++i];
            };
            if (a == "--frames") {
                o.frames = std::max(1, std::atoi(value().c_str()));
            } else if (a == "--sizes") {
                o.sizes = bench::parseSizes(value());
            } else if (a == "--only") {
                o.only = value();
                if (o.only != "table1" && o.only != "table2")
                    throw UsageError("--only: expected table1 or table2");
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
        if (!next.label.empty() || !next.assignments.empty())
            throw UsageError("--label/--set without a WORKSPACE after them");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_results: %s\n%s", e.what(), usage);
        return 2;
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s; %d frames a row\n", info.renderer.c_str(),
                    info.version.c_str(), o.frames);
        auto runScene = [&](const bench::SceneMaker& make) {
            if (o.only.empty() || o.only == "table1")
                bench::table1(make, o, o.sizes.back());
            if (o.only.empty() || o.only == "table2")
                bench::table2(make, o);
        };
        if (jobs.empty() || withShells) {
            runScene([] {
                bench::Scene s = bench::shells();
                bench::setOpacity(s, 0.6);
                return s;
            });
        }
        for (const auto& job : jobs) {
            runScene([&] {
                return bench::fromWorkspace(job.file, job.label, job.assignments, factory);
            });
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_results: %s\n", e.what());
        return 1;
    }
    return 0;
}
