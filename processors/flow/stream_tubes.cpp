#include "stream_tubes.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <map>

#include "algorithm/streamlines.h"
#include "core/logging.h"

namespace strata {

const ProcessorInfo& StreamTubes::processorInfo() {
    static const ProcessorInfo info{
        "StreamTubes", "Stream Tubes", "Flow",
        "Stream lines from random seeds (inside the flow or on a plane), integrated with "
        "adaptive RK4, swept into tubes coloured by speed through a colour map."};
    return info;
}

static TransferFunction speedRamp() {
    TransferFunction tf;
    tf.range = {0.0, 1.0};
    tf.points = {
        {0.0, {0.15, 0.25, 0.9, 1.0}}, {0.5, {0.9, 0.9, 0.9, 1.0}}, {1.0, {0.9, 0.15, 0.1, 1.0}}};
    return tf;
}

StreamTubes::StreamTubes(std::string identifier)
    : Processor(std::move(identifier)),
      seeding_("seeding", "Seeding", {"mask", "plane"}, "mask",
               "mask: uniformly where |v| > minSpeed; plane: uniformly on the plane's part "
               "inside the volume (where |v| > minSpeed)"),
      seedCount_("seeds", "Seeds", 200, 1, 1000000, "Number of stream lines"),
      seed_("seed", "Random seed", 1, 0, INT_MAX, "Same seed, same lines"),
      minSpeed_("minSpeed", "Min speed", 0.0, 0.0, 1e30,
                "Data units: seeds only where faster, lines end where the flow is this slow"),
      planePoint_("planePoint", "Plane point", glm::dvec3(0.0), glm::dvec3(-1e30), glm::dvec3(1e30),
                  "plane seeding: a world point on the plane"),
      planeNormal_("planeNormal", "Plane normal", glm::dvec3(0.0, 0.0, 1.0), glm::dvec3(-1e6),
                   glm::dvec3(1e6), "plane seeding: the plane's normal (any length but 0)"),
      direction_("direction", "Direction", {"both", "forward", "backward"}, "both",
                 "Integrate downstream, upstream or both from each seed"),
      maxLength_("maxLength", "Max length", 50.0, 1e-6, 1e12,
                 "Arc length per direction, world units"),
      tolerance_("tolerance", "Tolerance", 1e-3, 1e-9, 1.0,
                 "Local error per RK4 step in voxels (steps adapt between 0.001 and 1 voxel)"),
      radius_("radius", "Tube radius", 0.3, 1e-9, 1e9, "World units"),
      sides_("sides", "Sides", 8, 3, 64, "Vertices around each tube ring"),
      caps_("caps", "End caps", true, "Close both ends with flat discs"),
      colorMap_("colorMap", "Colour map", speedRamp(),
                "Speed (data units) to colour; set its range to the flow's speeds"),
      vectors_("vectors", "A 3-component vector volume (world vectors)"),
      mesh_("mesh", "The tubes; vertex colours by speed, scalar = speed") {
    addProperty(seeding_);
    addProperty(seedCount_);
    addProperty(seed_);
    addProperty(minSpeed_);
    addProperty(planePoint_);
    addProperty(planeNormal_);
    addProperty(direction_);
    addProperty(maxLength_);
    addProperty(tolerance_);
    addProperty(radius_);
    addProperty(sides_);
    addProperty(caps_);
    addProperty(colorMap_);
    addPort(vectors_);
    addPort(mesh_);
}

void StreamTubes::process() {
    const auto start = std::chrono::steady_clock::now();
    const auto volume = vectors_.getData();
    const VectorField field(*volume, "StreamTubes");
    const double voxel = std::min({volume->spacing.x, volume->spacing.y, volume->spacing.z});

    SplitMix64 rng(static_cast<std::uint64_t>(seed_.get()));
    const std::vector<glm::dvec3> seeds =
        seeding_.get() == "plane"
            ? seedsOnPlane(field, planePoint_.get(), planeNormal_.get(), seedCount_.get(),
                           minSpeed_.get(), rng, "StreamTubes")
            : seedsInMask(field, seedCount_.get(), minSpeed_.get(), rng, "StreamTubes");

    if (static_cast<int>(seeds.size()) < seedCount_.get()) {
        Log::warn(identifier(), "placed " + std::to_string(seeds.size()) + " of " +
                                    std::to_string(seedCount_.get()) +
                                    " seeds: little of the seed region is faster than minSpeed");
    }

    StreamlineParameters params;
    params.maxLength = maxLength_.get();
    params.tolerance = tolerance_.get() * voxel;
    params.minStep = 1e-3 * voxel;
    params.maxStep = 1.0 * voxel;
    params.initialStep = 0.5 * voxel;
    params.minSpeed = minSpeed_.get();
    const StreamlineDirection direction =
        direction_.get() == "forward"    ? StreamlineDirection::Forward
        : direction_.get() == "backward" ? StreamlineDirection::Backward
                                         : StreamlineDirection::Both;
    std::vector<Streamline> lines;
    lines.reserve(seeds.size());
    std::map<std::string, int> stops;
    double totalLength = 0;
    std::size_t points = 0;
    for (const glm::dvec3& s : seeds) {
        lines.push_back(traceStreamline(field, params, s, direction));
        const Streamline& line = lines.back();
        if (direction != StreamlineDirection::Forward)
            ++stops[toString(line.backwardStop)];
        if (direction != StreamlineDirection::Backward)
            ++stops[toString(line.forwardStop)];
        totalLength += line.length;
        points += line.points.size();
    }

    TubeParameters tube;
    tube.radius = radius_.get();
    tube.sides = sides_.get();
    tube.caps = caps_.get();
    const TransferFunction& tf = colorMap_.get();
    auto mesh = std::make_shared<Mesh>(
        sweepTubes(lines, tube, [&tf](double speed) { return glm::vec4(tf.sample(speed)); }));

    statistics_ = Json::object();
    statistics_["seedsRequested"] = seedCount_.get();
    statistics_["seedsPlaced"] = seeds.size();
    statistics_["linePoints"] = points;
    statistics_["meanLength"] =
        seeds.empty() ? 0.0 : totalLength / static_cast<double>(seeds.size());
    statistics_["stops"] = stops;
    statistics_["triangles"] = mesh->triangles.size();
    statistics_["milliseconds"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    mesh_.setData(std::move(mesh));
}

}  // namespace strata
