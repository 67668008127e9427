#include "noise_volume.h"

#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <numbers>

#include "algorithm/noise.h"

namespace strata {

const ProcessorInfo& NoiseVolume::processorInfo() {
    static const ProcessorInfo info{
        "NoiseVolume", "Noise Volume", "Flow",
        "Noise for 3D LIC at its own resolution: white (uniform, seeded) or sparse Halton "
        "points splatted as soft blobs, optionally Gaussian-blurred, with a feature size in "
        "data units (or a grid in voxels). A float32 volume over the box of the 'box' input "
        "(the flow), else over origin..origin+size."};
    return info;
}

NoiseVolume::NoiseVolume(std::string identifier)
    : Processor(std::move(identifier)),
      type_("type", "Type", {{Type::White, "white"}, {Type::Halton, "halton"}}, Type::Halton,
            "white: a uniform random value per voxel (dense, cluttered LIC); halton: sparse "
            "blobs at Halton points (clearer streaks, the paper's choice)"),
      units_("units", "Units", {{Units::World, "world"}, {Units::Voxels, "voxels"}}, Units::World,
             "world: featureSize and coverage in data units over the box, the grid follows; "
             "voxels: dimensions and points given (workspaces saved before this property load "
             "so)"),
      featureSize_("featureSize", "Feature size", 0.05, 1e-9, 1e30,
                   "units world: white: the voxel size; halton: the blob diameter, in data "
                   "units"),
      coverage_("coverage", "Coverage", 0.2, 1e-6, 10.0,
                "units world, halton: the blobs' total volume over the box's (overlaps counted "
                "each time); points = coverage x box volume / blob volume"),
      dimensions_("dimensions", "Dimensions", glm::ivec3(64), glm::ivec3(1), glm::ivec3(512),
                  "units voxels: voxels per axis, independent of the flow data"),
      seed_("seed", "Seed", 1, 0, INT_MAX,
            "white: selects the random values; halton: a random shift of all points modulo 1 "
            "(0: no shift)"),
      points_("points", "Points", 4096, 1, 10000000,
              "units voxels, halton: number of points (indices 1..points of the sequence)"),
      splatRadius_("splatRadius", "Splat radius", 1.5, 0.5, 64.0,
                   "halton: blob radius in voxels (units world: the voxels per blob radius the "
                   "grid is made with); the profile (1 - (d/r)^2)^2 falls to 0 there"),
      blur_("blur", "Blur", 0.0, 0.0, 16.0,
            "Gaussian standard deviation in noise voxels (0: none); lowers the noise frequency "
            "so coarse LIC steps do not alias"),
      origin_("origin", "Box origin", glm::dvec3(0.0), glm::dvec3(-1e30), glm::dvec3(1e30),
              "Without a 'box' input: world position of the first voxel (LIC ignores it: it "
              "samples noise in the vector volume's normalised box)"),
      size_("size", "Box size", glm::dvec3(1.0), glm::dvec3(1e-9), glm::dvec3(1e30),
            "Without a 'box' input: world extent from the first to the last voxel on each "
            "axis"),
      box_("box", "A volume (the flow) whose world box the noise covers", true),
      volume_("volume", "The noise: float32, one component, values in [0, 1]") {
    addProperty(type_);
    addProperty(units_);
    addProperty(featureSize_);
    addProperty(coverage_);
    addProperty(dimensions_);
    addProperty(seed_);
    addProperty(points_);
    addProperty(splatRadius_);
    addProperty(blur_);
    addProperty(origin_);
    addProperty(size_);
    addPort(box_);
    addPort(volume_);
}

void NoiseVolume::loaded(const Json& savedProperties) {
    // Before units existed the grid was given in voxels. A file written since names units
    // whenever it sets dimensions or points (world refuses them), so this finds the old files.
    if (!savedProperties.contains("units") &&
        (savedProperties.contains("dimensions") || savedProperties.contains("points"))) {
        units_.setValue(Units::Voxels);
    }
}

namespace {

std::string changedOnes(std::initializer_list<const Property*> properties) {
    std::string names;
    for (const Property* p : properties) {
        if (!p->isDefault())
            names += (names.empty() ? "" : ", ") + p->identifier() + " " + jsonText(p->toJson());
    }
    return names;
}

std::string vectorText(glm::dvec3 v) {
    return jsonText(Json(v.x)) + " x " + jsonText(Json(v.y)) + " x " + jsonText(Json(v.z));
}

}  // namespace

NoiseVolume::Box NoiseVolume::noiseBox() const {
    Box b{origin_.get(), size_.get(), glm::dmat3(1.0)};
    if (box_.isConnected()) {
        if (const std::string names = changedOnes({&origin_, &size_}); !names.empty()) {
            throw Error("NoiseVolume: " + names +
                        " apply without a 'box' input; the box is the input's");
        }
        const auto& box = box_.getData();
        // A piece of a volume stands for its whole grid (a data-parallel rank's).
        const glm::ivec3 dims = box->piece ? box->piece->wholeDimensions : box->dimensions;
        b.origin = box->piece ? box->piece->wholeOrigin : box->origin;
        b.orientation = box->orientation;
        b.extent = box->spacing * glm::dvec3(glm::max(dims - 1, glm::ivec3(0)));
    }
    return b;
}

NoiseVolume::Sampling NoiseVolume::sampling(const Box& box, bool world, bool halton) const {
    Sampling s{dimensions_.get(), glm::dvec3(splatRadius_.get()), points_.get()};
    if (!world)
        return s;
    const glm::dvec3 extent = box.extent;
    // Cubic voxels of this size (to the rounding of the box into whole voxels, at most half a
    // voxel over the extent); halton radii are then set per axis from the actual spacing, so
    // blobs are exactly round in the world.
    const double featureSize = featureSize_.get();
    const double voxel = halton ? featureSize / (2 * splatRadius_.get()) : featureSize;
    glm::dvec3 boxForVolume;
    for (int a = 0; a < 3; ++a) {
        const double n = extent[a] > 0 ? std::round(extent[a] / voxel) + 1 : 1;
        if (!(n <= dimensions_.maxValue()[a])) {
            throw Error("NoiseVolume: featureSize " + jsonText(Json(featureSize)) +
                        " over the box " + vectorText(extent) + " needs more than " +
                        std::to_string(dimensions_.maxValue()[a]) +
                        " voxels on an axis; use a featureSize of at least " +
                        jsonText(Json(featureSize * (n - 1) / (dimensions_.maxValue()[a] - 1))));
        }
        s.dims[a] = std::max(static_cast<int>(n), extent[a] > 0 ? 2 : 1);
        const double spacing = s.dims[a] > 1 ? extent[a] / (s.dims[a] - 1) : voxel;
        s.radius[a] = 0.5 * featureSize / spacing;
        boxForVolume[a] = extent[a] > 0 ? extent[a] : featureSize;
    }
    if (halton) {
        const double blobVolume = std::numbers::pi / 6 * featureSize * featureSize * featureSize;
        const double n = std::round(coverage_.get() * boxForVolume.x * boxForVolume.y *
                                    boxForVolume.z / blobVolume);
        if (!(n <= points_.maxValue())) {
            throw Error("NoiseVolume: coverage " + jsonText(Json(coverage_.get())) + " of blobs " +
                        jsonText(Json(featureSize)) + " across in the box " + vectorText(extent) +
                        " needs " + jsonText(Json(n)) + " points, more than " +
                        std::to_string(points_.maxValue()));
        }
        s.points = std::max(1, static_cast<int>(n));
    }
    return s;
}

void NoiseVolume::process() {
    const auto start = std::chrono::steady_clock::now();
    const bool world = units_.value() == Units::World;
    const bool halton = type_.value() == Type::Halton;
    if (const std::string names = world ? changedOnes({&dimensions_, &points_})
                                        : changedOnes({&featureSize_, &coverage_});
        !names.empty()) {
        throw Error("NoiseVolume: " + names + " apply to units '" + (world ? "voxels" : "world") +
                    "'; with units '" + units_.get() + "' set " +
                    (world ? "featureSize and coverage (data units)" : "dimensions and points"));
    }
    const Box box = noiseBox();
    const Sampling s = sampling(box, world, halton);
    const auto seed = static_cast<std::uint64_t>(seed_.get());
    NoiseGrid grid =
        halton ? haltonNoise(s.dims, s.points, s.radius, seed) : whiteNoise(s.dims, seed);
    gaussianBlur(grid, blur_.get());

    auto volume = std::make_shared<Volume>();
    volume->dimensions = s.dims;
    volume->components = 1;
    volume->format = VoxelFormat::Float32;
    volume->origin = box.origin;
    volume->orientation = box.orientation;
    for (int a = 0; a < 3; ++a) {
        // A single sample on an axis still needs a positive spacing; it covers the whole size.
        const double size = box.extent[a] > 0 ? box.extent[a] : size_.get()[a];
        volume->spacing[a] = s.dims[a] > 1 ? size / (s.dims[a] - 1) : size;
    }
    volume->fieldName = "noise";
    volume->bytes.resize(grid.values.size() * sizeof(float));
    std::memcpy(volume->bytes.data(), grid.values.data(), volume->bytes.size());
    volume->updateStatistics();
    volume_.setData(std::move(volume));
    pointsUsed_ = halton ? s.points : 0;
    milliseconds_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Json NoiseVolume::statistics() const {
    Json j = Json::object();
    if (const auto& v = volume_.getData()) {
        j["dimensions"] = {v->dimensions.x, v->dimensions.y, v->dimensions.z};
        j["spacing"] = {v->spacing.x, v->spacing.y, v->spacing.z};
        j["valueRange"] = {v->valueRange.x, v->valueRange.y};
        j["generateMilliseconds"] = milliseconds_;
        if (pointsUsed_ > 0)
            j["points"] = pointsUsed_;
    }
    return j;
}

}  // namespace strata
