#include "distribute.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "core/limits.h"
#include "core/network.h"
#include "core/property.h"
#include "core/strings.h"
#include "data/fragment_list.h"
#include "data/roles.h"
#include "data/volume.h"
#include "mpi_job.h"
#include "ports/fragment_list_port.h"
#include "ports/image_port.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata::cli {

namespace {

using Clock = std::chrono::steady_clock;

// Sends every peer its bytes and receives one message from every peer in `from`, sizes first
// (a compressed piece's size is known only to its sender). Returns the received messages in
// the order of `from`.
std::vector<std::vector<std::uint8_t>> exchangeBytes(
    MpiJob& job, int tag,
    const std::vector<std::pair<int, const std::vector<std::uint8_t>*>>& sends,
    const std::vector<int>& from, const std::string& what, CompositeFigures& figures) {
    std::vector<std::uint64_t> sizesOut(sends.size()), sizesIn(from.size());
    std::vector<Transfer> sizeSends, sizeReceives, dataSends, dataReceives;
    for (std::size_t i = 0; i < sends.size(); ++i) {
        sizesOut[i] = sends[i].second->size();
        sizeSends.push_back({sends[i].first, tag, &sizesOut[i], sizeof(std::uint64_t)});
    }
    for (std::size_t i = 0; i < from.size(); ++i)
        sizeReceives.push_back({from[i], tag, &sizesIn[i], sizeof(std::uint64_t)});
    job.exchange(sizeSends, sizeReceives, what);
    std::vector<std::vector<std::uint8_t>> received(from.size());
    for (std::size_t i = 0; i < from.size(); ++i) {
        received[i].resize(std::size_t(sizesIn[i]));
        dataReceives.push_back({from[i], tag + 1, received[i].data(), received[i].size()});
    }
    for (const auto& [peer, bytes] : sends) {
        dataSends.push_back(
            {peer, tag + 1, const_cast<std::uint8_t*>(bytes->data()), bytes->size()});
        figures.bytesSent += sizeof(std::uint64_t) + bytes->size();
    }
    job.exchange(dataSends, dataReceives, what);
    return received;
}

// Radix-k (modules/algorithm/bricks.h): in each round a rank splits what it holds into one
// part per member of its group, sends every other member that member's part, compressed, and
// composites the pieces of its own part in the group's visibility order. Afterwards rank r
// holds radixKRange(r) of the whole composite.
void radixK(MpiJob& job, const BrickTree& tree, const Camera& camera, std::vector<float>& image,
            CompositeFigures& figures) {
    const int rank = job.rank();
    const std::vector<int> factors = radixFactors(job.size());
    PixelRange held{0, image.size() / kPixelFloats};
    for (std::size_t round = 0; round < factors.size(); ++round) {
        const RadixGroup group = radixGroup(tree, camera, rank, int(round));
        const int k = int(group.members.size());
        std::vector<std::vector<std::uint8_t>> out(static_cast<std::size_t>(k));
        std::vector<std::pair<int, const std::vector<std::uint8_t>*>> sends;
        std::vector<int> from;
        for (int j = 0; j < k; ++j) {
            if (j == group.position)
                continue;
            const PixelRange part = directSendRange(j, k, held.count);
            out[std::size_t(j)] =
                compressPixels(image.data() + (held.first + part.first) * kPixelFloats, part.count);
            figures.uncompressedBytes += part.count * kPixelFloats * sizeof(float);
            sends.emplace_back(group.members[std::size_t(j)], &out[std::size_t(j)]);
            from.push_back(group.members[std::size_t(j)]);
        }
        std::vector<std::vector<std::uint8_t>> in =
            exchangeBytes(job, MpiJob::kFirstExchangeTag + 2 * int(round), sends, from,
                          "in compositing round " + std::to_string(round + 1) + " (radix " +
                              std::to_string(k) + ")",
                          figures);
        std::vector<std::vector<std::uint8_t>> pieces(static_cast<std::size_t>(k));
        for (std::size_t i = 0, j = 0; j < std::size_t(k); ++j) {
            if (int(j) != group.position)
                pieces[j] = std::move(in[i++]);
        }
        const PixelRange part = directSendRange(group.position, k, held.count);
        held = {held.first + part.first, part.count};
        compositeRound(group, pieces, image.data() + held.first * kPixelFloats, held.count);
    }
    figures.rounds = int(factors.size());
}

}  // namespace

void compositeAcrossRanks(MpiJob* job, const BrickTree& tree, const Camera& camera,
                          std::vector<float>& image, CompositeFigures& figures) {
    const auto start = Clock::now();
    if (!job || job->size() == 1) {
        figures.method = "none";
        figures.milliseconds = 0.0;
        return;
    }
    const int rank = job->rank(), ranks = job->size();
    const std::size_t pixels = image.size() / kPixelFloats;
    figures.method = radixKName(ranks);
    radixK(*job, tree, camera, image, figures);
    // Rank 0 gathers every rank's finished part, compressed too.
    const int tag = MpiJob::kFirstExchangeTag + 80;
    if (rank == 0) {
        std::vector<int> from;
        for (int r = 1; r < ranks; ++r)
            from.push_back(r);
        const auto parts =
            exchangeBytes(*job, tag, {}, from, "gathering the composited image", figures);
        for (int r = 1; r < ranks; ++r) {
            const PixelRange p = radixKRange(r, ranks, pixels);
            const auto& bytes = parts[std::size_t(r - 1)];
            decompressPixels(bytes.data(), bytes.size(), image.data() + p.first * kPixelFloats,
                             p.count);
        }
    } else {
        const PixelRange p = radixKRange(rank, ranks, pixels);
        const std::vector<std::uint8_t> bytes =
            compressPixels(image.data() + p.first * kPixelFloats, p.count);
        figures.uncompressedBytes += p.count * kPixelFloats * sizeof(float);
        exchangeBytes(*job, tag, {{0, &bytes}}, {}, "sending the composited image to rank 0",
                      figures);
    }
    figures.milliseconds = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// ---- the data-parallel run of a network ------------------------------------------------------

namespace {

double millisecondsSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

Json boundsJson(const Bounds& b) {
    return {{b.min.x, b.min.y, b.min.z}, {b.max.x, b.max.y, b.max.z}};
}

// Every rank's boxes merged box by box (maxima of the maxima and of the negated minima), so
// that all ranks hold the same boxes. Empty boxes merge as none.
void mergeBoundsAcrossRanks(MpiJob* job, std::vector<Bounds>& boxes) {
    std::vector<double> v;
    for (const Bounds& b : boxes)
        v.insert(v.end(), {-b.min.x, -b.min.y, -b.min.z, b.max.x, b.max.y, b.max.z});
    if (job)
        job->reduce(v, true, MpiJob::kFirstExchangeTag + 90, "the scene's bounds");
    for (std::size_t i = 0; i < boxes.size(); ++i) {
        boxes[i].min = {-v[i * 6], -v[i * 6 + 1], -v[i * 6 + 2]};
        boxes[i].max = {v[i * 6 + 3], v[i * 6 + 4], v[i * 6 + 5]};
    }
}

// What the ranks agree on for the piece processors (data/roles.h).
class RankAgreement : public PieceAgreement {
public:
    RankAgreement(MpiJob* job) : job_(job) {}
    void setBrick(const Bounds& brick) { brick_ = brick; }
    const Bounds& brick() const override { return brick_; }
    void maxima(std::vector<double>& values) override {
        reduce(values, true, MpiJob::kFirstExchangeTag + 94, "a whole-data maximum");
    }
    void sums(std::vector<double>& values) override {
        reduce(values, false, MpiJob::kFirstExchangeTag + 96, "a whole-data sum");
    }
    // Set when a reduction stopped because a rank failed: the processor that asked reports an
    // Error of its own, which the run turns back into the job's JobAbandoned.
    const std::optional<std::string>& abandoned() const { return abandoned_; }

private:
    void reduce(std::vector<double>& values, bool maximum, int tag, const std::string& what) {
        if (!job_)
            return;
        try {
            job_->reduce(values, maximum, tag, what);
        } catch (const JobAbandoned& e) {
            abandoned_ = e.what();
            throw;
        }
    }

    MpiJob* job_;
    Bounds brick_;
    std::optional<std::string> abandoned_;
};

}  // namespace

struct DataParallelRun::Impl {
    Network* network = nullptr;
    const ExecutionPlan* plan = nullptr;
    MpiJob* job = nullptr;
    int rank = 0, ranks = 1;
    // The views (FragmentCollector) whose clip boxes are the bricks, and the renderers
    // (HybridCompositor) whose images are composited: by role (data/roles.h).
    std::vector<ViewRole*> views;
    std::vector<BrickCompositorRole*> renderers;
    std::vector<Processor*> collectors, compositors;  // their processors
    std::vector<glm::dvec4> backgrounds;              // straight RGBA, each compositor's own
    std::vector<std::string> upstreamTargets;
    std::vector<std::string> compositorTargets;
    // The writers of the renderers' per-brick outputs (deep images): they run on every rank,
    // after its render, with "_rank<r>" after the frame's suffix.
    std::vector<FrameWriterRole*> brickWriters;
    // Pieces (PieceRole): the processors that compute only their brick's part, in the plan's
    // order, and the sources among them that give the whole grids the split is made from
    // (none: every rank computes all inputs and the split follows them, as before).
    std::vector<PieceRole*> pieces;
    std::vector<std::shared_ptr<const Volume>> grids;
    std::string gridKey;  // the grids' geometry the split was made for
    double finestVoxel = 1.0;
    Json pieceFigures = Json::object();
    std::unique_ptr<RankAgreement> agreement;
    // The split, kept while the inputs stay the same objects (held, so that a new object
    // cannot take an old one's address).
    std::vector<std::shared_ptr<const void>> splitInputs;
    BrickTree tree;
    double workVoxels = 0.0, workTriangles = 0.0;  // this rank's share of the work points
    // Figures over all frames.
    int frames = 0;
    // inputs: the sources and filters (the first frame reads the data); render: the brick's
    // capture and resolve with the image's download; composite: the exchange and blending.
    double inputsMs = 0.0, renderMs = 0.0, compositeMs = 0.0, splitMs = 0.0;
    std::uint64_t compositeBytes = 0, compositeRawBytes = 0;
    std::string method = "none";
    std::uint64_t fragments = 0, voxels = 0, drawnTriangles = 0;
    double work = 0.0;  // this brick's share of the split's weight (voxels and triangles)

    // Every volume and mesh of the scene (the collectors' meshes and volumes, the compositors'
    // volumes), as the collector's fit sees them.
    void sceneInputs(std::vector<std::shared_ptr<const Mesh>>& meshes,
                     std::vector<std::shared_ptr<const Volume>>& volumes) const {
        auto addVolume = [&](std::shared_ptr<const Volume> v) {
            if (v && std::find(volumes.begin(), volumes.end(), v) == volumes.end())
                volumes.push_back(std::move(v));
        };
        // Whatever meshes and volumes are wired into the views and renderers, by data type.
        forEachSource([&](const OutportBase* o) {
            if (const auto* mesh = dynamic_cast<const MeshOutport*>(o)) {
                if (auto m = mesh->getData())
                    meshes.push_back(std::move(m));
            } else if (const auto* volume = dynamic_cast<const VolumeOutport*>(o)) {
                addVolume(volume->getData());
            }
        });
    }

    // Every outport wired into a view's or a renderer's inports.
    template <class F>
    void forEachSource(F&& f) const {
        for (const std::vector<Processor*>* group : {&collectors, &compositors})
            for (const Processor* p : *group)
                for (const InportBase* in : p->inports())
                    for (const OutportBase* o : in->connections())
                        f(o);
    }

    void split() {
        std::vector<std::shared_ptr<const Mesh>> meshes;
        std::vector<std::shared_ptr<const Volume>> volumes;
        sceneInputs(meshes, volumes);
        std::vector<std::shared_ptr<const void>> inputs(meshes.begin(), meshes.end());
        inputs.insert(inputs.end(), volumes.begin(), volumes.end());
        if (!tree.nodes.empty() && inputs == splitInputs)
            return;
        const auto start = Clock::now();
        Bounds scene;
        for (const auto& m : meshes)
            scene.extend(m->bounds());
        for (const auto& v : volumes)
            scene.extend(v->worldBounds());
        applySplit(scene, workPoints(meshes, volumes));
        splitInputs = inputs;
        splitMs += millisecondsSince(start);
    }

    // The split from the sources' whole grids, before anything is read (the same on every
    // rank: the same headers), and every piece's region: the brick grown by how far the
    // processors after it read around their output. Again only when a grid changes.
    void splitFromGrids() {
        const auto start = Clock::now();
        grids.clear();
        std::string key;
        for (PieceRole* p : pieces) {
            if (auto grid = p->wholeGrid()) {
                const Bounds b = grid->worldBounds();
                key += jsonText(
                           Json::array({grid->dimensions.x, grid->dimensions.y, grid->dimensions.z,
                                        b.min.x, b.min.y, b.min.z, b.max.x, b.max.y, b.max.z})) +
                       ";";
                grids.push_back(std::move(grid));
            }
        }
        if (grids.empty() || (!tree.nodes.empty() && key == gridKey))
            return;  // no source of pieces: the split follows the data
        Bounds scene;
        finestVoxel = std::numeric_limits<double>::infinity();
        for (const auto& g : grids) {
            scene.extend(g->worldBounds());
            for (int k = 0; k < 3; ++k) {
                if (g->dimensions[k] > 1)
                    finestVoxel = std::min(finestVoxel, g->spacing[k]);
            }
        }
        if (!std::isfinite(finestVoxel))
            finestVoxel = 1.0;
        applySplit(scene, workPoints({}, grids));
        gridKey = key;
        setRegions();
        splitMs += millisecondsSince(start);
    }

    // Each piece's region: its rank's brick grown by the reach of what reads it (the views
    // nothing, the renderers their two ghost voxels, a piece its own region's growth plus its
    // inputReach), computed from the last processor back.
    void setRegions() {
        const Bounds brick = tree.brick(rank);
        std::vector<double> grow(pieces.size(), 0.0);
        for (std::size_t i = pieces.size(); i-- > 0;) {
            double g = 0.0;
            for (const OutportBase* o : pieces[i]->processor().outports()) {
                for (const InportBase* in : o->connections()) {
                    Processor* c = in->owner();
                    if (std::find(compositors.begin(), compositors.end(), c) != compositors.end())
                        g = std::max(g, 2.0 * finestVoxel);
                    for (std::size_t j = i + 1; j < pieces.size(); ++j) {
                        if (&pieces[j]->processor() == c)
                            g = std::max(g, grow[j] + pieces[j]->inputReach(finestVoxel));
                    }
                }
            }
            grow[i] = g;
        }
        if (!agreement)
            agreement = std::make_unique<RankAgreement>(job);
        agreement->setBrick(brick);
        for (std::size_t i = 0; i < pieces.size(); ++i) {
            Bounds region = brick;
            region.min -= glm::dvec3(grow[i]);
            region.max += glm::dvec3(grow[i]);
            pieces[i]->setAgreement(agreement.get());
            pieces[i]->setRegion(region);
        }
    }

    void applySplit(const Bounds& scene, const std::vector<WorkPoint>& points) {
        tree = splitBricks(scene, points, ranks);
        const Bounds brick = tree.brick(rank);
        workVoxels = workTriangles = 0.0;
        double allVoxels = 0.0, allTriangles = 0.0;
        for (const WorkPoint& p : points) {
            allVoxels += p.voxels;
            allTriangles += p.triangles;
        }
        for (const WorkPoint& p : points) {
            if (glm::all(glm::greaterThanEqual(p.position, brick.min)) &&
                glm::all(glm::lessThan(p.position, brick.max))) {
                workVoxels += p.voxels;
                workTriangles += p.triangles;
            }
        }
        // The same weights as the split: each kind's share, half each when both are present.
        const double both = allVoxels > 0.0 && allTriangles > 0.0 ? 0.5 : 1.0;
        work = (allVoxels > 0.0 ? both * workVoxels / allVoxels : 0.0) +
               (allTriangles > 0.0 ? both * workTriangles / allTriangles : 0.0);
        const Json box = Json::array(
            {brick.min.x, brick.min.y, brick.min.z, brick.max.x, brick.max.y, brick.max.z});
        for (ViewRole* v : views)
            v->clipBoxProperty()->setJson(box, "--distribute data");
    }

    // What each view's fit frames on this rank (its meshes' boxes, its and its renderers'
    // volumes' whole grids), merged across the ranks, so that every rank fits the camera to
    // the whole scene although it holds only pieces.
    void agreeSceneBounds() {
        std::vector<Bounds> boxes;
        for (const ViewRole* v : views)
            boxes.push_back(v->localSceneBounds());
        mergeBoundsAcrossRanks(job, boxes);
        for (std::size_t i = 0; i < views.size(); ++i)
            views[i]->setSceneBounds(boxes[i].empty() ? std::nullopt
                                                      : std::optional<Bounds>(boxes[i]));
    }

    // The sources and filters of a frame. A rank that failed while another waited for it in a
    // processor's agreement stops that processor with an Error; the waiting rank stops as at a
    // frame's agreement (JobAbandoned), not as a failure of its own.
    RunStatistics runInputs() {
        try {
            return network->compile(upstreamTargets).run();
        } catch (const Error&) {
            if (agreement && agreement->abandoned())
                throw JobAbandoned(*agreement->abandoned());
            throw;
        }
    }

    // What the pieces hold, for the statistics (from the last run of each).
    void collectPieceFigures(const RunStatistics& ran) {
        for (const auto& record : ran.ran) {
            if (record.statistics.is_object() && record.statistics.contains("piece"))
                pieceFigures[record.identifier] = record.statistics["piece"];
        }
    }

    // The processors that can compute their brick's part: those with PieceRole whose every
    // reader is one of them, a view, or a renderer taking a styled volume (or a mesh) from
    // it; removing one that fails can make its producers fail, so until nothing changes.
    void findPieces() {
        std::vector<Processor*> upstream;
        for (const std::string& id : upstreamTargets) {
            for (Processor* p : plan->order())
                if (p->identifier() == id)
                    upstream.push_back(p);
        }
        // The ancestors of the views and renderers, in the plan's order.
        std::vector<Processor*> ancestors;
        std::vector<Processor*> todo = upstream;
        while (!todo.empty()) {
            Processor* p = todo.back();
            todo.pop_back();
            if (std::find(ancestors.begin(), ancestors.end(), p) != ancestors.end())
                continue;
            ancestors.push_back(p);
            for (const InportBase* in : p->inports())
                for (const OutportBase* o : in->connections())
                    todo.push_back(o->owner());
        }
        std::vector<Processor*> candidates;
        for (Processor* p : plan->order()) {
            if (std::find(ancestors.begin(), ancestors.end(), p) != ancestors.end() &&
                roleOf<PieceRole>(*p) && !roleOf<ViewRole>(*p) && !roleOf<BrickCompositorRole>(*p))
                candidates.push_back(p);
        }
        auto isOne = [](const std::vector<Processor*>& group, const Processor* p) {
            return std::find(group.begin(), group.end(), p) != group.end();
        };
        for (bool changed = true; changed;) {
            changed = false;
            for (auto it = candidates.begin(); it != candidates.end();) {
                const PieceRole* role = roleOf<PieceRole>(**it);
                bool ok = true;
                for (const OutportBase* o : (*it)->outports()) {
                    for (const InportBase* in : o->connections()) {
                        const Processor* c = in->owner();
                        const bool volume = in->dataTypeName() == dataTypeName<Volume>();
                        if (isOne(candidates, c) || isOne(collectors, c))
                            continue;
                        if (isOne(compositors, c) && (!volume || role->stylesVolumes()))
                            continue;
                        ok = false;
                    }
                }
                if (ok) {
                    ++it;
                } else {
                    it = candidates.erase(it);
                    changed = true;
                }
            }
        }
        for (Processor* p : candidates)
            pieces.push_back(roleOf<PieceRole>(*p));
    }
};

DataParallelRun::DataParallelRun(Network& network, const ExecutionPlan& plan, MpiJob* job,
                                 const std::string& workspace)
    : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.network = &network;
    m.plan = &plan;
    m.job = job;
    m.rank = job ? job->rank() : 0;
    m.ranks = job ? job->size() : 1;
    for (Processor* p : plan.order()) {
        if (auto* view = roleOf<ViewRole>(*p)) {
            m.views.push_back(view);
            m.collectors.push_back(p);
        }
        if (auto* renderer = roleOf<BrickCompositorRole>(*p)) {
            m.renderers.push_back(renderer);
            m.compositors.push_back(p);
        }
    }
    if (m.compositors.empty())
        throw UsageError("--distribute data: " + workspace +
                         " has no image renderer feeding a writer (a HybridCompositor); nothing "
                         "to composite");
    for (ViewRole* v : m.views) {
        const std::string who =
            v->processor().info().identifier + " '" + v->processor().identifier() + "'";
        if (!v->clipBoxProperty()) {
            throw UsageError("--distribute data: " + who +
                             " cannot be clipped to a brick (it has no clip box)");
        }
        if (!v->clipBoxProperty()->get().empty()) {
            throw UsageError("--distribute data: " + who +
                             " sets a clipBox; the bricks are the clip boxes here");
        }
    }
    for (BrickCompositorRole* r : m.renderers) {
        Processor& c = r->processor();
        const std::string who = c.info().identifier + " '" + c.identifier() + "'";
        for (const auto& [out, what] : r->uncompositableOutports()) {
            if (!out->connections().empty()) {
                throw UsageError("--distribute data: " + who + ": its " + out->identifier() +
                                 " output is read, but " + what +
                                 " of bricks are not composited; disconnect it");
            }
        }
        for (const OutportBase* out : r->perBrickOutports()) {
            for (const InportBase* reader : out->connections()) {
                auto* writer = dynamic_cast<FrameWriterRole*>(reader->owner());
                if (!writer) {
                    throw UsageError("--distribute data: " + who + ": its " + out->identifier() +
                                     " output is read by " + reader->owner()->identifier() +
                                     ", but each rank holds only its brick's; only a writer "
                                     "(one file per rank) may read it");
                }
                m.brickWriters.push_back(writer);
            }
        }
        // A supersampled capture is composited per sub-sample: the renderer hands out its
        // resolve before the downsample, which rank 0 does after compositing.
        r->setSubsampleOutput(true);
        m.backgrounds.emplace_back(0.0);
        r->imageOutport().setReadOutside(true);
        m.compositorTargets.push_back(c.identifier());
    }
    // What the split needs: the processors feeding the views' and renderers' inputs (but the
    // fragments, which are the views' own).
    m.forEachSource([&](const OutportBase* o) {
        if (std::find(m.collectors.begin(), m.collectors.end(), o->owner()) == m.collectors.end())
            m.upstreamTargets.push_back(o->owner()->identifier());
    });
    std::sort(m.upstreamTargets.begin(), m.upstreamTargets.end());
    m.upstreamTargets.erase(std::unique(m.upstreamTargets.begin(), m.upstreamTargets.end()),
                            m.upstreamTargets.end());
    m.findPieces();
}

DataParallelRun::~DataParallelRun() {
    // The network may render on after this run (nothing does today): as one process again.
    for (BrickCompositorRole* r : impl_->renderers)
        r->setSubsampleOutput(false);
    for (PieceRole* p : impl_->pieces) {
        p->setRegion(std::nullopt);
        p->setAgreement(nullptr);
    }
    for (ViewRole* v : impl_->views)
        v->setSceneBounds(std::nullopt);
}

RunStatistics DataParallelRun::renderFrame() {
    Impl& m = *impl_;
    // The bricks' images are composited over a transparent background, which is applied once,
    // after compositing. The property keeps the user's value between frames (a sweep or a
    // camera path may set it, also to transparent), and is transparent only during the render.
    struct Transparent {
        Impl& m;
        explicit Transparent(Impl& impl) : m(impl) {
            for (std::size_t i = 0; i < m.renderers.size(); ++i) {
                ColorAlphaProperty& background = m.renderers[i]->backgroundProperty();
                m.backgrounds[i] = background.get();
                background.set(glm::dvec4(0.0));
            }
        }
        ~Transparent() {
            for (std::size_t i = 0; i < m.renderers.size(); ++i)
                m.renderers[i]->backgroundProperty().set(m.backgrounds[i]);
        }
    } transparent(m);
    RunStatistics stats;
    const auto start = Clock::now();
    auto add = [&](const RunStatistics& s) {
        stats.ran.insert(stats.ran.end(), s.ran.begin(), s.ran.end());
    };
    // This rank's part: the inputs, the split (the same on every rank: the same data and the
    // same code), the brick's capture and resolve.
    // With pieces the split comes first, from the sources' headers, and each rank computes
    // only its bricks' parts; the ranks then agree that all of them have their inputs and on
    // the scene's box that the views fit.
    if (!m.pieces.empty())
        m.splitFromGrids();
    if (!m.upstreamTargets.empty()) {
        const RunStatistics inputs = m.runInputs();
        m.collectPieceFigures(inputs);
        add(inputs);
    }
    m.inputsMs += millisecondsSince(start);
    if (m.grids.empty()) {
        m.split();
    } else {
        if (m.job)
            m.job->agreeFrameReady();
        m.agreeSceneBounds();
    }
    const auto renderStart = Clock::now();
    const RunStatistics rendered = m.network->compile(m.compositorTargets).run();
    add(rendered);
    if (!m.brickWriters.empty()) {
        // Each rank's file of its brick: the frame's name with the rank after it. Left so, the
        // writer stays valid and rank 0's run of the rest does not write it again.
        std::vector<std::string> ids;
        for (FrameWriterRole* w : m.brickWriters) {
            StringProperty& suffix = w->suffixProperty();
            const std::string mine = "_rank" + std::to_string(m.rank);
            const std::string now = suffix.get();
            if (now.size() < mine.size() ||
                now.compare(now.size() - mine.size(), mine.size(), mine))
                suffix.setJson(now + mine, "--distribute data");
            ids.push_back(w->processor().identifier());
        }
        add(m.network->compile(ids).run());
    }
    std::vector<std::vector<float>> images;
    std::vector<BrickCompositorRole*> composite;
    for (BrickCompositorRole* r : m.renderers) {
        if (!rendered.didRun(r->processor().identifier()))
            continue;  // unchanged: rank 0 still holds last frame's composite
        composite.push_back(r);
        const Image& image = *r->imageOutport().getData();
        std::vector<float> packed(image.color.size() * kPixelFloats);
        for (std::size_t p = 0; p < image.color.size(); ++p) {
            for (int k = 0; k < 4; ++k)
                packed[p * kPixelFloats + std::size_t(k)] = image.color[p][k];
            packed[p * kPixelFloats + 4] = image.depth[p];
        }
        images.push_back(std::move(packed));
    }
    const auto isOneOf = [](const std::string& id, const std::vector<Processor*>& group) {
        return std::any_of(group.begin(), group.end(),
                           [&](const Processor* p) { return p->identifier() == id; });
    };
    for (const auto& record : rendered.ran) {
        if (isOneOf(record.identifier, m.collectors))
            m.drawnTriangles = record.statistics.value("drawnTriangles", std::uint64_t(0));
        if (isOneOf(record.identifier, m.compositors)) {
            m.fragments = record.statistics.value("fragments", std::uint64_t(0));
            m.voxels = record.statistics.value("volumeVoxels", std::uint64_t(0));
        }
    }
    const double frameRenderMs = millisecondsSince(renderStart);
    m.renderMs += frameRenderMs;
    double frameCompositeMs = 0.0;
    std::uint64_t frameBytes = 0, frameRawBytes = 0;

    // Every rank rendered its brick (or the job stops here), then the images are composited.
    if (m.job)
        m.job->agreeFrameReady();
    for (std::size_t i = 0; i < composite.size(); ++i) {
        BrickCompositorRole* r = composite[i];
        Processor* c = &r->processor();
        const auto& sources = r->fragmentsInport().connections();
        const auto* fragments =
            sources.empty() ? nullptr : dynamic_cast<const FragmentListOutport*>(sources.front());
        const auto list = fragments ? fragments->getData() : nullptr;
        if (!list)
            throw Error("--distribute data: '" + c->identifier() + "' rendered no fragment list");
        CompositeFigures figures;
        compositeAcrossRanks(m.job, m.tree, list->camera, images[i], figures);
        m.compositeMs += figures.milliseconds;
        frameCompositeMs += figures.milliseconds;
        frameBytes += figures.bytesSent;
        frameRawBytes += figures.uncompressedBytes;
        m.compositeBytes += figures.bytesSent;
        m.compositeRawBytes += figures.uncompressedBytes;
        m.method = figures.method;
        if (m.rank != 0)
            continue;
        const std::size_t index = std::size_t(
            std::find(m.compositors.begin(), m.compositors.end(), c) - m.compositors.begin());
        const glm::dvec4 bg = m.backgrounds[index];
        const glm::vec4 background(glm::vec3(glm::dvec3(bg) * bg.a), float(bg.a));
        Outport<Image>& out = r->imageOutport();
        const Image& brickImage = *out.getData();
        // The background first, per sub-sample, as the resolve applies it on one process;
        // then the box filter, as downsample.comp runs after the resolve.
        std::vector<float>& sum = images[i];
        const std::size_t subsamples = sum.size() / kPixelFloats;
        for (std::size_t p = 0; p < subsamples; ++p) {
            float* s = sum.data() + p * kPixelFloats;
            const glm::vec4 c4 = glm::vec4(s[0], s[1], s[2], s[3]) + (1.0f - s[3]) * background;
            for (int k = 0; k < 4; ++k)
                s[k] = c4[k];
        }
        const int n = list->samplesPerAxis;
        const int width = brickImage.width / n, height = brickImage.height / n;
        if (n > 1) {
            if (brickImage.width != width * n || brickImage.height != height * n)
                throw Error("--distribute data: '" + c->identifier() + "' gave a " +
                            std::to_string(brickImage.width) + "x" +
                            std::to_string(brickImage.height) + " image for " +
                            std::to_string(n * n) + " samples per pixel (a bug)");
            sum = downsampleSubsamples(sum, width, height, n);
        }
        auto image = std::make_shared<Image>();
        image->width = width;
        image->height = height;
        const std::size_t pixels = std::size_t(width) * std::size_t(height);
        image->color.resize(pixels);
        image->depth.resize(pixels);
        for (std::size_t p = 0; p < pixels; ++p) {
            const float* s = sum.data() + p * kPixelFloats;
            image->color[p] = glm::vec4(s[0], s[1], s[2], s[3]);
            image->depth[p] = s[4];
        }
        out.setData(std::move(image));
    }
    ++m.frames;
    // This frame's figures of this rank, among the processors' records (the benchmark takes
    // medians over frames from them).
    ProcessorRunRecord record;
    record.identifier = "distribute";
    record.type = "DataParallel";
    record.milliseconds = frameRenderMs + frameCompositeMs;
    record.residentBytes = residentBytes();
    record.peakResidentBytes = peakResidentBytes();
    record.statistics = {{"rank", m.rank},
                         {"renderMs", frameRenderMs},
                         {"compositeMs", frameCompositeMs},
                         {"compositeBytesSent", frameBytes},
                         {"compositeUncompressedBytes", frameRawBytes},
                         {"compositing", m.method},
                         {"fragments", m.fragments},
                         {"volumeVoxels", m.voxels}};
    stats.ran.push_back(std::move(record));
    if (m.rank == 0)
        add(m.plan->run());
    stats.milliseconds = millisecondsSince(start);
    return stats;
}

Json dataParallelSummary(const Json& ranks) {
    auto imbalance = [&](const char* key) {
        double slowest = 0.0, sum = 0.0;
        for (const Json& r : ranks) {
            const double v = r.value(key, 0.0);
            slowest = std::max(slowest, v);
            sum += v;
        }
        const double mean = ranks.empty() ? 0.0 : sum / double(ranks.size());
        return mean > 0.0 ? slowest / mean : 1.0;
    };
    Json j;
    j["renderImbalance"] = imbalance("renderMs");
    j["fragmentImbalance"] = imbalance("fragments");
    j["voxelImbalance"] = imbalance("volumeVoxels");
    j["workImbalance"] = imbalance("brickWork");
    double slowestComposite = 0.0;
    for (const Json& r : ranks)
        slowestComposite = std::max(slowestComposite, r.value("compositeMs", 0.0));
    j["slowestCompositeMs"] = slowestComposite;
    j["compositing"] = ranks.empty() ? Json("none") : ranks[0].value("compositing", Json("none"));
    return j;
}

Json DataParallelRun::statistics() const {
    const Impl& m = *impl_;
    Json j;
    j["brick"] = m.tree.nodes.empty() ? Json() : boundsJson(m.tree.brickInScene(m.rank));
    j["brickVoxels"] = m.workVoxels;
    j["brickTriangles"] = m.workTriangles;
    j["fragments"] = m.fragments;
    j["volumeVoxels"] = m.voxels;
    j["drawnTriangles"] = m.drawnTriangles;
    j["brickWork"] = m.work;
    j["inputsMs"] = m.inputsMs;
    j["splitMs"] = m.splitMs;
    j["renderMs"] = m.renderMs;
    j["compositeMs"] = m.compositeMs;
    j["compositeBytesSent"] = m.compositeBytes;
    j["compositeUncompressedBytes"] = m.compositeRawBytes;
    j["compositing"] = m.method;
    j["dataFrames"] = m.frames;
    j["peakResidentBytes"] = peakResidentBytes();  // the rank's peak so far
    Json pieces = Json::array();
    for (PieceRole* p : m.pieces)
        pieces.push_back(p->processor().identifier());
    j["pieceProcessors"] = pieces;
    j["pieces"] = m.pieceFigures;
    j["splitFrom"] = m.grids.empty() ? "data" : "headers";
    return j;
}

}  // namespace strata::cli
