// Molecule benchmarks (issue 6), on carbonic anhydrase II (data/1CA2.pdb, data/hca-bind_hca.pqr):
//
//  potential   ChargeVolume on hca.pqr: grid spacing x cutoff, GPU time (timer query, median of
//              the repeats) and error against the exact double-precision sum on the same grid.
//  licorice    LicoriceMesh tessellation (sides, sphere subdivisions): triangles, build time and
//  ribbon      frame time; RibbonMesh tessellation (segments, profile sides) likewise. Frames
//              render opaque licorice and 60 % ribbons through FragmentCollector +
//              HybridCompositor; times are GPU timer medians from the processors' statistics()
//              and the wall time of a frame (capture + resolve + read-back).
//
//   strata_bench_molecule [--repeats N] [--size S] [--only potential|licorice|ribbon]
//                         [--spacings 2,1,0.75] [--data DIR]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>

#include "../tests/gl/render_fixture.h"
#include "algorithm/electrostatics.h"
#include "algorithm/ribbon.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "gl/context.h"
#include "hybrid/hybrid_module.h"
#include "io/pdb_reader.h"
#include "processors/molecule/charge_volume.h"
#include "processors/molecule/licorice_mesh.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"

namespace strata::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct Options {
    int repeats = 5;
    int size = 400;
    std::string only;
    std::vector<double> spacings = {2.0, 1.0, 0.75};
    std::string data = STRATA_BENCH_DATA_DIR;
};

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

void potentialTable(const Options& o) {
    const auto molecule = readMolecule(o.data + "/hca-bind_hca.pqr").molecule;
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    auto& charge = network.emplace<ChargeVolume>("charge");
    network.connect("in.molecule", "charge.input");
    input.set(molecule);
    const ExecutionPlan plan = network.compile({"charge"});
    const double cutoffs[] = {0.0, 8.0, 12.0, 16.0, 24.0};
    for (const double debye : {0.0, 7.85}) {
        std::printf(
            "\n#### ChargeVolume on hca.pqr (%zu atoms), dielectric 78.54, %s, padding 5 Å\n\n",
            molecule->atoms.size(), debye > 0 ? "Debye length 7.85 Å (150 mM)" : "no screening");
        std::printf(
            "| spacing (Å) | grid | cutoff (Å) | GPU ms (median of %d) | ratio to exact | max abs "
            "error "
            "(kT/e) | RMS error (kT/e) | max error / max abs potential |\n",
            o.repeats);
        std::printf("|---|---|---|---|---|---|---|---|\n");
        for (const double spacing : o.spacings) {
            PotentialParameters exactParams;
            exactParams.debyeLength = debye;
            const PotentialGrid grid = gridAround(molecule->bounds(), spacing, 5.0);
            auto charges = chargesOf(*molecule, exactParams.minimumRadius);
            std::erase_if(charges, [](const PointCharge& c) { return c.charge == 0.0; });
            const auto cpuStart = Clock::now();
            const std::vector<double> exact = potentialOnGrid(charges, grid, exactParams);
            const double cpuMs = msSince(cpuStart);
            double maxAbs = 0.0;
            for (double v : exact)
                maxAbs = std::max(maxAbs, std::abs(v));
            double exactMs = 0.0;
            for (const double cutoff : cutoffs) {
                charge.property("spacing")->setJson(spacing, "bench");
                charge.property("ionicStrength")->setJson(0.0, "bench");
                charge.property("debyeLength")->setJson(debye, "bench");
                charge.property("cutoff")->setJson(cutoff, "bench");
                std::vector<double> times;
                for (int r = -1; r < o.repeats; ++r) {  // one warm-up (shader compile)
                    charge.invalidate(InvalidationLevel::Output);
                    plan.run();
                    if (r >= 0)
                        times.push_back(
                            charge.statistics()["gpuMilliseconds"]["potential"].get<double>());
                }
                const auto volume =
                    static_cast<VolumeOutport*>(charge.outport("volume"))->getData();
                double maxError = 0.0, sumSquares = 0.0;
                const float* values = reinterpret_cast<const float*>(volume->bytes.data());
                for (std::size_t i = 0; i < exact.size(); ++i) {
                    const double e = double(values[i]) - exact[i];
                    maxError = std::max(maxError, std::abs(e));
                    sumSquares += e * e;
                }
                const double ms = median(times);
                if (cutoff == 0.0)
                    exactMs = ms;
                std::printf("| %g | %d x %d x %d | %s | %.1f | %.2f | %.3g | %.3g | %.2g |\n",
                            spacing, grid.dimensions.x, grid.dimensions.y, grid.dimensions.z,
                            cutoff == 0.0 ? "none (exact)" : std::to_string(int(cutoff)).c_str(),
                            ms, ms / exactMs, maxError,
                            std::sqrt(sumSquares / double(exact.size())), maxError / maxAbs);
                std::fflush(stdout);
            }
            std::printf(
                "| %g | (CPU double reference, one run: %.0f ms; max abs potential %.3g kT/e) | | "
                "| | | | |\n",
                spacing, cpuMs, maxAbs);
        }
    }
}

// Licorice (opaque) and ribbons (60 %) of 1CA2 through the A-buffer, frame after frame.
class Scene {
public:
    explicit Scene(int size) {
        licorice_ = &network_.emplace<test::MeshInput>("licorice");
        ribbon_ = &network_.emplace<test::MeshInput>("ribbon");
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        network_.emplace<test::ImageCapture>("capture");
        network_.connect("licorice.mesh", "collect.meshes");
        network_.connect("ribbon.mesh", "collect.meshes");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        collect_->size().set({size, size});
        collect_->camera().set(proteinCamera());
        collect_->property("layout")->setJson("pagedList", "bench");
    }
    // The camera of workspaces/protein.json.
    static Camera proteinCamera() {
        Camera c;
        c.from = {-7.3, 110.0, 90.0};
        c.to = {-7.3, 0.5, 16.8};
        c.up = {0.0, 0.0, 1.0};
        c.fovY = 35.0;
        c.nearPlane = 1.0;
        c.farPlane = 1000.0;
        return c;
    }
    void set(std::shared_ptr<const Mesh> licorice, std::shared_ptr<const Mesh> ribbon) {
        licorice_->set(std::move(licorice));
        ribbon_->set(std::move(ribbon));
    }
    struct Frame {
        double wall = 0, opaque = 0, capture = 0, resolve = 0;
        double fragments = 0;
    };
    Frame run(int repeats) {
        const ExecutionPlan plan = network_.compile();
        std::vector<double> wall, opaque, capture, resolve;
        Frame f;
        for (int r = -2; r < repeats; ++r) {
            collect_->invalidate(InvalidationLevel::Output);
            const auto start = Clock::now();
            plan.run();
            const double ms = msSince(start);
            if (r < 0)
                continue;
            const Json c = collect_->statistics();
            wall.push_back(ms);
            opaque.push_back(c["gpuMilliseconds"].value("opaque", 0.0));
            capture.push_back(c["gpuMilliseconds"].value("capture", 0.0));
            resolve.push_back(compose_->statistics()["gpuMilliseconds"]["resolve"].get<double>());
            f.fragments = c["fragments"].get<double>();
        }
        f.wall = median(wall);
        f.opaque = median(opaque);
        f.capture = median(capture);
        f.resolve = median(resolve);
        return f;
    }

private:
    Network network_;
    test::MeshInput* licorice_;
    test::MeshInput* ribbon_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
};

std::shared_ptr<Molecule> protein(const Options& o) {
    MoleculeReadOptions read;
    read.dropWaters = true;
    auto m = readMolecule(o.data + "/1CA2.pdb", read).molecule;
    m->bonds = computeBonds(m->atoms, 0.45);
    return m;
}

// Triangle corners whose vertex normal points to the other side than the triangle's winding
// (0 for a clean, outward-facing surface; tests/unit/molecule checks the settings it names).
std::size_t invertedCorners(const Mesh& mesh) {
    std::size_t count = 0;
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
        const glm::dvec3 face = glm::cross(b - a, c - a);
        for (unsigned v : {t.x, t.y, t.z})
            count += glm::dot(face, glm::dvec3(mesh.normals[v])) > 0.0 ? 0 : 1;
    }
    return count;
}

template <class Build>
std::pair<std::shared_ptr<Mesh>, double> timedBuild(int repeats, Build build) {
    std::vector<double> times;
    std::shared_ptr<Mesh> mesh;
    for (int r = 0; r < repeats; ++r) {
        const auto start = Clock::now();
        mesh = build();
        times.push_back(msSince(start));
    }
    return {mesh, median(times)};
}

std::shared_ptr<Mesh> ribbonMesh(const Molecule& m, int segments, int sides) {
    RibbonSettings s;
    s.segmentsPerResidue = segments;
    s.profileSides = sides;
    auto mesh = buildRibbon(m, s);
    mesh->opacity = 0.6f;
    return mesh;
}

void tessellationTables(const Options& o) {
    const auto m = protein(o);
    Scene scene(o.size);
    const auto defaultLicorice = LicoriceMesh::build(*m, LicoriceSettings{});
    const auto defaultRibbon = ribbonMesh(*m, 8, 12);

    if (o.only.empty() || o.only == "licorice") {
        std::printf(
            "\n#### LicoriceMesh on 1CA2 (%zu atoms, %zu bonds), ribbons fixed at 8 x 12; %d x %d, "
            "medians of %d frames\n\n",
            m->atoms.size(), m->bonds.size(), o.size, o.size, o.repeats);
        struct Row {
            int sides, levels;
            std::size_t triangles = 0, inverted = 0;
            double buildMs = 0;
            Scene::Frame frame;
        };
        std::vector<Row> rows = {{6, 0}, {8, 1}, {12, 2}, {16, 3}, {24, 4}};
        for (Row& row : rows) {
            LicoriceSettings s;
            s.sides = row.sides;
            s.sphereSubdivisions = row.levels;
            const auto [mesh, buildMs] =
                timedBuild(o.repeats, [&] { return LicoriceMesh::build(*m, s); });
            scene.set(mesh, defaultRibbon);
            row.triangles = mesh->triangles.size();
            row.inverted = invertedCorners(*mesh);
            row.buildMs = buildMs;
            row.frame = scene.run(o.repeats);
        }
        const double reference = rows[2].frame.wall;  // the defaults, 12 x 2
        std::printf(
            "| sides | sphere levels | licorice triangles | inverted corners | build ms | opaque "
            "pass GPU ms "
            "| capture GPU ms | resolve GPU ms | frame wall ms | frame / default |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n");
        for (const Row& r : rows) {
            std::printf("| %d | %d | %zu | %zu | %.1f | %.2f | %.2f | %.2f | %.1f | %.2f |\n",
                        r.sides, r.levels, r.triangles, r.inverted, r.buildMs, r.frame.opaque,
                        r.frame.capture, r.frame.resolve, r.frame.wall, r.frame.wall / reference);
        }
        std::fflush(stdout);
    }
    if (o.only.empty() || o.only == "ribbon") {
        std::printf(
            "\n#### RibbonMesh on 1CA2 (256 residues) at 60 %% opacity, licorice fixed at 12 x 2; "
            "%d x %d, "
            "medians of %d frames\n\n",
            o.size, o.size, o.repeats);
        struct Row {
            int segments, sides;
            std::size_t triangles = 0, inverted = 0;
            double buildMs = 0;
            Scene::Frame frame;
        };
        std::vector<Row> rows = {{2, 4}, {2, 8}, {4, 8}, {8, 12}, {16, 24}, {32, 32}};
        for (Row& row : rows) {
            const auto [mesh, buildMs] =
                timedBuild(o.repeats, [&] { return ribbonMesh(*m, row.segments, row.sides); });
            scene.set(defaultLicorice, mesh);
            row.triangles = mesh->triangles.size();
            row.inverted = invertedCorners(*mesh);
            row.buildMs = buildMs;
            row.frame = scene.run(o.repeats);
        }
        const double reference = rows[3].frame.wall;  // the defaults, 8 x 12
        std::printf(
            "| segments | profile sides | ribbon triangles | inverted corners | build ms | "
            "fragments "
            "| opaque pass GPU ms | capture GPU ms | resolve GPU ms | frame wall ms | frame / "
            "default |\n"
            "|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (const Row& r : rows) {
            std::printf(
                "| %d | %d | %zu | %zu | %.1f | %.0f | %.2f | %.2f | %.2f | %.1f | %.2f |\n",
                r.segments, r.sides, r.triangles, r.inverted, r.buildMs, r.frame.fragments,
                r.frame.opaque, r.frame.capture, r.frame.resolve, r.frame.wall,
                r.frame.wall / reference);
        }
    }
}

Options parse(int argc, char** argv) {
    Options o;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "strata_bench_molecule: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--repeats") {
            o.repeats = std::max(1, std::stoi(next()));
        } else if (a == "--size") {
            o.size = std::stoi(next());
        } else if (a == "--only") {
            o.only = next();
        } else if (a == "--data") {
            o.data = next();
        } else if (a == "--spacings") {
            o.spacings.clear();
            std::stringstream list(next());
            for (std::string item; std::getline(list, item, ',');)
                o.spacings.push_back(std::stod(item));
        } else {
            std::fprintf(stderr, "strata_bench_molecule: unknown argument '%s'\n", a.c_str());
            std::exit(2);
        }
    }
    return o;
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    const bench::Options o = bench::parse(argc, argv);
    ProcessorFactory factory;
    registerHybridModule(factory);  // the shader search path
    gl::Context& context = gl::Context::shared();
    std::printf("OpenGL: %s (%s)\n", context.info().renderer.c_str(),
                context.info().version.c_str());
    try {
        if (o.only.empty() || o.only == "potential")
            bench::potentialTable(o);
        if (o.only.empty() || o.only == "licorice" || o.only == "ribbon")
            bench::tessellationTables(o);
    } catch (const Error& e) {
        std::fprintf(stderr, "strata_bench_molecule: %s\n", e.what());
        return 1;
    }
    return 0;
}
