// A-buffer scene benchmarks (issue 3): the paper's Table 1 layouts, A-buffer against plain
// rasterization, and what sorting costs. Every time is a median over repeated frames of GPU
// timer queries per pass (capture = everything the FragmentCollector timed, resolve = the
// compositor's pass); ratios compare rows measured in the same run.
//
//   strata_bench_abuffer [--frames N] [--size S] [--svg DIR] [--only table1|raster|sort]

#include <cstdio>
#include <cstring>
#include <string>

#include "../tests/gl/render_fixture.h"
#include "algorithm/primitives.h"
#include "core/processor_factory.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "plot.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"

namespace strata::bench {
namespace {

struct Options {
    int frames = 10;
    int size = 800;
    std::string svgDir;
    std::string only;
};

// A network MeshInput... -> collector -> compositor -> capture, rendered frame after frame.
class Bench {
public:
    explicit Bench(int meshes) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        network_.emplace<test::ImageCapture>("capture");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        for (int i = 0; i < meshes; ++i) {
            auto& input = network_.emplace<test::MeshInput>("m" + std::to_string(i));
            network_.connect("m" + std::to_string(i) + ".mesh", "collect.meshes");
            inputs_.push_back(&input);
        }
    }
    void setMesh(int i, std::shared_ptr<const Mesh> mesh) {
        inputs_[std::size_t(i)]->set(std::move(mesh));
    }
    void set(Processor& p, const char* name, const Json& value) {
        p.property(name)->setJson(value, name);
    }
    FragmentCollector& collect() { return *collect_; }
    HybridCompositor& compose() { return *compose_; }

    struct Frame {
        double capture = 0, resolve = 0, opaque = 0;
        Json collector, compositor;
    };
    // Two warm-up frames (shader compiles, buffer growth), then `frames` measured ones.
    std::vector<Frame> run(int frames) {
        const ExecutionPlan plan = network_.compile();
        std::vector<Frame> out;
        for (int f = -2; f < frames; ++f) {
            collect_->invalidate(InvalidationLevel::Output);
            plan.run();
            Frame frame;
            frame.collector = collect_->statistics();
            frame.compositor = compose_->statistics();
            frame.capture = totalGpuMilliseconds(frame.collector);
            frame.opaque = frame.collector["gpuMilliseconds"].value("opaque", 0.0);
            frame.resolve = frame.compositor["gpuMilliseconds"]["resolve"].get<double>();
            if (f >= 0)
                out.push_back(frame);
        }
        return out;
    }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    std::vector<test::MeshInput*> inputs_;
};

std::shared_ptr<Mesh> shell(double radius, int slices, int stacks, glm::vec3 color, float opacity) {
    auto mesh = std::make_shared<Mesh>(uvSphere({0, 0, 0}, radius, slices, stacks));
    mesh->color = color;
    mesh->opacity = opacity;
    return mesh;
}

Camera framing(double halfHeight) {
    Camera camera;
    camera.from = {0, 0, 6};
    camera.fovY = 2 * glm::degrees(std::atan(halfHeight / 6));
    camera.nearPlane = 0.5;
    camera.farPlane = 20;
    return camera;
}

double medianOf(const std::vector<Bench::Frame>& frames, double Bench::Frame::*field) {
    std::vector<double> v;
    for (const auto& f : frames)
        v.push_back(f.*field);
    return median(v);
}

void table1(const Options& o) {
    // Six nested translucent spheres seen from outside, framed so most pixels see all twelve
    // surfaces: mean depth complexity about 12, as in the paper's Table 1 scene.
    Bench bench(6);
    for (int i = 0; i < 6; ++i) {
        bench.setMesh(
            i, shell(1.0 + 0.2 * i, 96, 48, {0.2f + 0.12f * i, 0.5f, 0.9f - 0.12f * i}, 0.2f));
    }
    bench.collect().size().set({o.size, o.size});
    bench.collect().camera().set(framing(1.05));
    struct Row {
        const char* layout;
        int maxDepth;
        int pageSize;
        double paperFps;
    };
    const Row rows[] = {{"layered", 64, 0, 22},    {"layered", 128, 0, 18},
                        {"pagedList", 64, 8, 18},  {"pagedList", 128, 8, 16},
                        {"pagedList", 128, 2, 15}, {"pagedList", 128, 1, 14},
                        {"linkedList", 128, 0, 0}, {"counted", 128, 0, 0}};
    std::printf("\n### Table 1: layouts (%dx%d, six nested shells, opacity 0.2)\n\n", o.size,
                o.size);
    std::printf(
        "| layout | max depth | page size | capture ms | resolve ms | frame ms | FPS | bytes/pixel "
        "| mean depth complexity | speed vs row 1 | paper FPS | paper vs row 1 |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    double first = 0;
    for (const Row& row : rows) {
        bench.set(bench.collect(), "layout", row.layout);
        bench.set(bench.collect(), "maxDepth", row.maxDepth);
        if (row.pageSize)
            bench.set(bench.collect(), "pageSize", row.pageSize);
        bench.set(bench.compose(), "maxFragments", row.maxDepth);
        const auto frames = bench.run(o.frames);
        const double capture = medianOf(frames, &Bench::Frame::capture);
        const double resolve = medianOf(frames, &Bench::Frame::resolve);
        const double total = capture + resolve;
        if (first == 0)
            first = total;
        const Json& c = frames.back().collector;
        const Json& r = frames.back().compositor;
        std::printf(
            "| %s | %d | %s | %.1f | %.1f | %.1f | %.2f | %.1f | %.2f | %.2f | %s | %s |\n",
            row.layout, row.maxDepth, row.pageSize ? std::to_string(row.pageSize).c_str() : "-",
            capture, resolve, total, 1000.0 / total, c["bytesPerPixel"].get<double>(),
            r["meanDepthComplexity"].get<double>(), first / total,
            row.paperFps > 0 ? (std::to_string(int(row.paperFps))).c_str() : "-",
            row.paperFps > 0 ? std::to_string(row.paperFps / 22.0).substr(0, 4).c_str() : "-");
        std::fflush(stdout);
    }
}

void rasterComparison(const Options& o) {
    // Three nested shells, about 650k triangles in all, at 800x800: a plain z-buffered render of
    // the same triangles (every shell opaque: the pre-pass alone) against capture + resolve of
    // the same shells at opacity 0.3.
    Bench bench(3);
    const int slices = 466, stacks = 233;  // 2 * 466 * 232 = 216,224 triangles per shell
    for (int i = 0; i < 3; ++i)
        bench.setMesh(i, shell(1.0 + 0.3 * i, slices, stacks, {0.8f, 0.4f, 0.2f}, 1.0f));
    bench.collect().size().set({o.size, o.size});
    bench.collect().camera().set(framing(1.7));
    const auto plain = bench.run(o.frames);
    const double plainMs = medianOf(plain, &Bench::Frame::opaque);
    std::printf("\n### A-buffer against plain rasterization (%dx%d, 3 shells, %d triangles)\n\n",
                o.size, o.size, 3 * 2 * slices * (stacks - 1));
    std::printf("plain z-buffered render (opaque pre-pass only): %.1f ms GPU\n\n", plainMs);
    std::printf(
        "| layout | capture ms | resolve ms | capture + resolve ms | ratio to plain | target "
        "|\n|---|---|---|---|---|---|\n");
    for (int i = 0; i < 3; ++i)
        bench.setMesh(i, shell(1.0 + 0.3 * i, slices, stacks, {0.8f, 0.4f, 0.2f}, 0.3f));
    for (const char* layout : {"linkedList", "pagedList", "layered", "counted"}) {
        bench.set(bench.collect(), "layout", layout);
        bench.set(bench.collect(), "maxDepth", 16);
        const auto frames = bench.run(o.frames);
        const double capture = medianOf(frames, &Bench::Frame::capture);
        const double resolve = medianOf(frames, &Bench::Frame::resolve);
        const double ratio = (capture + resolve) / plainMs;
        std::printf("| %s | %.1f | %.1f | %.1f | %.2f | %s |\n", layout, capture, resolve,
                    capture + resolve, ratio, ratio <= 1.5 ? "met (<= 1.5)" : "missed (> 1.5)");
        std::fflush(stdout);
    }
}

void sortCost(const Options& o) {
    // N screen-filling quads: every pixel holds exactly N fragments. Resolve time with sorting
    // off, insertion sort only, and shell sort only.
    // 320x320: 128 fragments a pixel still fit one storage block (105 MB) on llvmpipe.
    const int size = std::min(o.size, 320);
    std::printf("\n### What sorting costs (%dx%d, N screen-filling quads, resolve pass only)\n\n",
                size, size);
    std::printf(
        "| depth complexity N | sort off ms | insertion ms | shell ms | insertion / off | shell / "
        "insertion |\n|---|---|---|---|---|---|\n");
    Series off{"sort off", {}, {}}, insertion{"insertion sort", {}, {}},
        shellSeries{"shell sort", {}, {}};
    for (int n : {2, 4, 8, 16, 32, 64, 128}) {
        Bench bench(1);
        auto mesh = std::make_shared<Mesh>();
        std::uint32_t seed = 1;
        for (int q = 0; q < n; ++q) {
            seed = seed * 1664525u + 1013904223u;
            const float z = -1.0f + 2.0f * float(seed % 10000) / 10000.0f;
            const auto base = static_cast<unsigned>(mesh->positions.size());
            for (glm::vec2 c :
                 {glm::vec2(-9, -9), glm::vec2(9, -9), glm::vec2(9, 9), glm::vec2(-9, 9)}) {
                mesh->positions.emplace_back(c, z);
                mesh->normals.emplace_back(0, 0, 1);
            }
            mesh->triangles.push_back({base, base + 1, base + 2});
            mesh->triangles.push_back({base, base + 2, base + 3});
        }
        mesh->opacity = 0.05f;
        bench.setMesh(0, mesh);
        bench.collect().size().set({size, size});
        bench.collect().camera().set(framing(1.0));
        bench.set(bench.collect(), "layout", "counted");
        bench.set(bench.compose(), "maxFragments", 128);
        bench.set(bench.compose(), "terminationOpacity", 1.0);
        double t[3];
        int k = 0;
        for (auto [sort, insertionMax] :
             {std::pair{false, 1024}, std::pair{true, 1024}, std::pair{true, 1}}) {
            bench.set(bench.compose(), "sort", sort);
            bench.set(bench.compose(), "insertionSortMax", insertionMax);
            t[k++] = medianOf(bench.run(o.frames), &Bench::Frame::resolve);
        }
        std::printf("| %d | %.2f | %.2f | %.2f | %.2f | %.2f |\n", n, t[0], t[1], t[2], t[1] / t[0],
                    t[2] / t[1]);
        std::fflush(stdout);
        for (auto* s : {&off, &insertion, &shellSeries})
            s->x.push_back(n);
        off.y.push_back(t[0]);
        insertion.y.push_back(t[1]);
        shellSeries.y.push_back(t[2]);
    }
    if (!o.svgDir.empty()) {
        writePlot(o.svgDir + "/abuffer_sort_cost.svg", {off, insertion, shellSeries},
                  {"Resolve time against depth complexity (" + std::to_string(size) + "x" +
                       std::to_string(size) + ", llvmpipe)",
                   "fragments per pixel", "resolve GPU ms", true, true});
    }
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    bench::Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--frames" && i + 1 < argc)
            o.frames = std::atoi(argv[++i]);
        else if (a == "--size" && i + 1 < argc)
            o.size = std::atoi(argv[++i]);
        else if (a == "--svg" && i + 1 < argc)
            o.svgDir = argv[++i];
        else if (a == "--only" && i + 1 < argc)
            o.only = argv[++i];
        else {
            std::fprintf(stderr,
                         "usage: strata_bench_abuffer [--frames N] [--size S] [--svg DIR] [--only "
                         "table1|raster|sort]\n");
            return 2;
        }
    }
    try {
        ProcessorFactory factory;
        registerHybridModule(factory);  // shader search path
        const auto& info = gl::Context::shared().info();
        std::printf("renderer: %s, %s; median of %d frames\n", info.renderer.c_str(),
                    info.version.c_str(), o.frames);
        if (o.only.empty() || o.only == "table1")
            bench::table1(o);
        if (o.only.empty() || o.only == "raster")
            bench::rasterComparison(o);
        if (o.only.empty() || o.only == "sort")
            bench::sortCost(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_abuffer: %s\n", e.what());
        return 1;
    }
    return 0;
}
