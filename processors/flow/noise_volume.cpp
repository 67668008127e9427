#include "noise_volume.h"

#include <chrono>
#include <climits>
#include <cstring>

#include "algorithm/noise.h"

namespace strata {

const ProcessorInfo& NoiseVolume::processorInfo() {
    static const ProcessorInfo info{
        "NoiseVolume", "Noise Volume", "Flow",
        "Noise for 3D LIC at its own resolution: white (uniform, seeded) or sparse Halton "
        "points splatted as soft blobs, optionally Gaussian-blurred. A float32 volume over the "
        "unit cube (or the box origin..origin+size)."};
    return info;
}

NoiseVolume::NoiseVolume(std::string identifier)
    : Processor(std::move(identifier)),
      type_("type", "Type", {"white", "halton"}, "halton",
            "white: a uniform random value per voxel (dense, cluttered LIC); halton: sparse "
            "blobs at Halton points (clearer streaks, the paper's choice)"),
      dimensions_("dimensions", "Dimensions", glm::ivec3(64), glm::ivec3(1), glm::ivec3(512),
                  "Voxels per axis, independent of the flow data"),
      seed_("seed", "Seed", 1, 0, INT_MAX,
            "white: selects the random values; halton: a random shift of all points modulo 1 "
            "(0: no shift)"),
      points_("points", "Points", 4096, 1, 10000000,
              "halton: number of points (indices 1..points of the sequence)"),
      splatRadius_("splatRadius", "Splat radius", 1.5, 0.5, 64.0,
                   "halton: blob radius in voxels; the profile (1 - (d/r)^2)^2 falls to 0 there"),
      blur_("blur", "Blur", 0.0, 0.0, 16.0,
            "Gaussian standard deviation in voxels (0: none); lowers the noise frequency so "
            "coarse LIC steps do not alias"),
      origin_("origin", "Box origin", glm::dvec3(0.0), glm::dvec3(-1e30), glm::dvec3(1e30),
              "World position of the first voxel (LIC ignores it: it samples noise in the "
              "vector volume's normalised box)"),
      size_("size", "Box size", glm::dvec3(1.0), glm::dvec3(1e-9), glm::dvec3(1e30),
            "World extent from the first to the last voxel on each axis"),
      volume_("volume", "The noise: float32, one component, values in [0, 1]") {
    addProperty(type_);
    addProperty(dimensions_);
    addProperty(seed_);
    addProperty(points_);
    addProperty(splatRadius_);
    addProperty(blur_);
    addProperty(origin_);
    addProperty(size_);
    addPort(volume_);
}

void NoiseVolume::process() {
    const auto start = std::chrono::steady_clock::now();
    const glm::ivec3 dims = dimensions_.get();
    const auto seed = static_cast<std::uint64_t>(seed_.get());
    NoiseGrid grid = type_.get() == "white"
                         ? whiteNoise(dims, seed)
                         : haltonNoise(dims, points_.get(), splatRadius_.get(), seed);
    gaussianBlur(grid, blur_.get());

    auto volume = std::make_shared<Volume>();
    volume->dimensions = dims;
    volume->components = 1;
    volume->format = VoxelFormat::Float32;
    volume->origin = origin_.get();
    for (int a = 0; a < 3; ++a) {
        // A single sample on an axis still needs a positive spacing; it covers the whole size.
        volume->spacing[a] = dims[a] > 1 ? size_.get()[a] / (dims[a] - 1) : size_.get()[a];
    }
    volume->fieldName = "noise";
    volume->bytes.resize(grid.values.size() * sizeof(float));
    std::memcpy(volume->bytes.data(), grid.values.data(), volume->bytes.size());
    volume->updateStatistics();
    volume_.setData(std::move(volume));
    milliseconds_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

Json NoiseVolume::statistics() const {
    Json j = Json::object();
    if (const auto& v = volume_.getData()) {
        j["dimensions"] = {v->dimensions.x, v->dimensions.y, v->dimensions.z};
        j["valueRange"] = {v->valueRange.x, v->valueRange.y};
        j["generateMilliseconds"] = milliseconds_;
    }
    return j;
}

}  // namespace strata
