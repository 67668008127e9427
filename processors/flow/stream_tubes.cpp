#include "stream_tubes.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "algorithm/streamlines.h"
#include "core/error.h"
#include "core/logging.h"

namespace strata {

const ProcessorInfo& StreamTubes::processorInfo() {
    static const ProcessorInfo info{
        "StreamTubes", "Stream Tubes", "Flow",
        "Stream lines from random seeds (inside the flow or on a plane), integrated with "
        "adaptive RK4, swept into tubes coloured through a colour map by speed or by the "
        "value of a scalar volume (shear stress, pressure) along them."};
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
      seeding_("seeding", "Seeding", {{Seeding::Mask, "mask"}, {Seeding::Plane, "plane"}},
               Seeding::Mask,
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
      direction_("direction", "Direction",
                 {{StreamlineDirection::Both, "both"},
                  {StreamlineDirection::Forward, "forward"},
                  {StreamlineDirection::Backward, "backward"}},
                 StreamlineDirection::Both,
                 "Integrate downstream, upstream or both from each seed"),
      maxLength_("maxLength", "Max length", 50.0, 1e-6, 1e12,
                 "Arc length per direction, world units"),
      tolerance_("tolerance", "Tolerance", 1e-3, 1e-9, 1.0,
                 "Local error per RK4 step in voxels (steps adapt between 0.001 and 1 voxel)"),
      radius_("radius", "Tube radius", 0.3, 1e-9, 1e9, "World units"),
      sides_("sides", "Sides", 8, 3, 64, "Vertices around each tube ring"),
      caps_("caps", "End caps", true, "Close both ends with flat discs"),
      colorMap_("colorMap", "Colour map", speedRamp(),
                "Speed (data units), or the `scalars` volume's value when one is connected, to "
                "colour; set its range to the values' range"),
      vectors_("vectors", "A 3-component vector volume (world vectors)"),
      scalars_("scalars",
               "Optional: a one-component volume to colour by instead of speed, sampled "
               "trilinearly at each line point in its own grid (voxels that are NaN, outside "
               "the data, do not count; a point with none around it takes the nearest finite "
               "value along its line; a line with none at all is grey, its scalar NaN)",
               true),
      mesh_("mesh", "The tubes; vertex colours and scalar by speed or by `scalars`") {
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
    addPort(scalars_);
    addPort(mesh_);
}

namespace {

// The value of a one-component volume at a world point: trilinear over the eight voxels around
// it that are finite, their weights renormalised (so a point next to NaN voxels, outside the
// data of a resampled grid, takes the finite side's value); NaN when none is, or outside the
// grid's box.
double sampleFinite(const Volume& volume, const glm::dmat4& worldToIndex, const glm::dvec3& world) {
    const glm::dvec3 p = glm::dvec3(worldToIndex * glm::dvec4(world, 1.0));
    const glm::ivec3 d = volume.dimensions;
    double sum = 0, weights = 0;
    for (int a = 0; a < 3; ++a) {
        if (!(p[a] >= -1e-9 && p[a] <= d[a] - 1 + 1e-9))
            return std::numeric_limits<double>::quiet_NaN();
    }
    const glm::ivec3 i0 = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), d - 1);
    const glm::dvec3 f = glm::clamp(p - glm::dvec3(i0), 0.0, 1.0);
    for (int c = 0; c < 8; ++c) {
        const glm::ivec3 o((c & 1), (c >> 1) & 1, (c >> 2) & 1);
        const glm::ivec3 i = glm::min(i0 + o, d - 1);
        const double w = (o.x ? f.x : 1 - f.x) * (o.y ? f.y : 1 - f.y) * (o.z ? f.z : 1 - f.z);
        const double v = volume.value(i.x, i.y, i.z);
        if (w > 0 && std::isfinite(v)) {
            sum += w * v;
            weights += w;
        }
    }
    return weights > 0 ? sum / weights : std::numeric_limits<double>::quiet_NaN();
}

// Replaces every line's speeds by the scalar volume's values at its points; a point without a
// finite value takes the nearest finite one along its line (NaN for a line with none). Returns
// how many points had no finite value of their own.
std::size_t colourByScalars(std::vector<Streamline>& lines, const Volume& scalars) {
    const glm::dmat4 worldToIndex = glm::inverse(scalars.indexToWorld());
    std::size_t missing = 0;
    for (Streamline& line : lines) {
        std::vector<double> values(line.points.size());
        for (std::size_t i = 0; i < values.size(); ++i)
            values[i] = sampleFinite(scalars, worldToIndex, line.points[i]);
        // The nearest finite value before and after each point, in two sweeps.
        const std::size_t n = values.size();
        std::vector<std::size_t> before(n, SIZE_MAX), after(n, SIZE_MAX);
        for (std::size_t i = 0; i < n; ++i) {
            before[i] = std::isfinite(values[i]) ? i : (i > 0 ? before[i - 1] : SIZE_MAX);
        }
        for (std::size_t i = n; i-- > 0;) {
            after[i] = std::isfinite(values[i]) ? i : (i + 1 < n ? after[i + 1] : SIZE_MAX);
        }
        for (std::size_t i = 0; i < n; ++i) {
            if (std::isfinite(values[i])) {
                line.speeds[i] = values[i];
                continue;
            }
            ++missing;
            const std::size_t b = before[i], a = after[i];
            if (b == SIZE_MAX && a == SIZE_MAX)
                line.speeds[i] = std::numeric_limits<double>::quiet_NaN();
            else if (a == SIZE_MAX || (b != SIZE_MAX && i - b <= a - i))
                line.speeds[i] = values[b];
            else
                line.speeds[i] = values[a];
        }
    }
    return missing;
}

}  // namespace

std::vector<glm::dvec3> StreamTubes::placeSeeds(const VectorField& field) {
    SplitMix64 rng(static_cast<std::uint64_t>(seed_.get()));
    const std::vector<glm::dvec3> seeds =
        seeding_.value() == Seeding::Plane
            ? seedsOnPlane(field, planePoint_.get(), planeNormal_.get(), seedCount_.get(),
                           minSpeed_.get(), rng, "StreamTubes")
            : seedsInMask(field, seedCount_.get(), minSpeed_.get(), rng, "StreamTubes");
    if (static_cast<int>(seeds.size()) < seedCount_.get()) {
        Log::warn(identifier(), "placed " + std::to_string(seeds.size()) + " of " +
                                    std::to_string(seedCount_.get()) +
                                    " seeds: little of the seed region is faster than minSpeed");
    }
    return seeds;
}

StreamlineParameters StreamTubes::streamlineParameters(double voxel) const {
    StreamlineParameters params;
    params.maxLength = maxLength_.get();
    params.tolerance = tolerance_.get() * voxel;
    params.minStep = 1e-3 * voxel;
    params.maxStep = 1.0 * voxel;
    params.initialStep = 0.5 * voxel;
    params.minSpeed = minSpeed_.get();
    return params;
}

void StreamTubes::process() {
    const auto start = std::chrono::steady_clock::now();
    const auto volume = vectors_.getData();
    const VectorField field(*volume, "StreamTubes");
    const double voxel = std::min({volume->spacing.x, volume->spacing.y, volume->spacing.z});

    const std::vector<glm::dvec3> seeds = placeSeeds(field);
    const StreamlineParameters params = streamlineParameters(voxel);
    const StreamlineDirection direction = direction_.value();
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

    std::size_t scalarMissing = 0;
    if (const auto scalars = scalars_.getData()) {
        if (scalars->components != 1) {
            throw Error("StreamTubes: scalars '" + scalars->fieldName + "' has " +
                        std::to_string(scalars->components) + " components, expected 1");
        }
        scalars->validate("StreamTubes");
        scalarMissing = colourByScalars(lines, *scalars);
    }

    TubeParameters tube;
    tube.radius = radius_.get();
    tube.sides = sides_.get();
    tube.caps = caps_.get();
    const TransferFunction& tf = colorMap_.get();
    // A line without any finite scalar (wholly outside the scalar volume's data) is grey, its
    // scalar NaN: no colour of the map would be true for it.
    auto mesh = std::make_shared<Mesh>(sweepTubes(lines, tube, [&tf](double value) {
        return std::isfinite(value) ? glm::vec4(tf.sample(value)) : glm::vec4(0.5f, 0.5f, 0.5f, 1);
    }));

    statistics_ = Json::object();
    statistics_["seedsRequested"] = seedCount_.get();
    statistics_["seedsPlaced"] = seeds.size();
    statistics_["linePoints"] = points;
    statistics_["meanLength"] =
        seeds.empty() ? 0.0 : totalLength / static_cast<double>(seeds.size());
    statistics_["stops"] = stops;
    statistics_["triangles"] = mesh->triangles.size();
    statistics_["colouredBy"] = scalars_.getData() ? scalars_.getData()->fieldName : "speed";
    if (scalars_.getData())
        statistics_["pointsWithoutScalar"] = scalarMissing;
    statistics_["milliseconds"] =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    mesh_.setData(std::move(mesh));
}

}  // namespace strata
