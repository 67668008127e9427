#pragma once

#include "core/processor.h"
#include "data/roles.h"
#include "ports/volume_port.h"

namespace strata {

// Noise for 3D LIC, at a resolution of its own (independent of the flow data; LicVolume samples
// it in the vector volume's normalised box). Output: a float32 scalar volume over a box: the
// `box` input's (connect the vector volume, so noise and flow cover the same box), else the one
// from `origin` to `origin + size` (the unit cube by default).
//   white:  uniform values in [0, 1), reproducible per seed (modules/algorithm/noise.h).
//   halton: sparse noise (the paper's Fig. 5b): points of the Halton sequence in bases 2, 3, 5,
//           each splatted as a soft blob.
// Sizes: with `units` world (the default) the feature size is in data units and the grid
// follows from the box: white voxels of featureSize, halton blobs of diameter featureSize
// (round in the world on any box) sampled with splatRadius voxels per radius, coverage the
// blobs' total volume over the box's. With units voxels, `dimensions`, `points` and
// `splatRadius` voxels are given directly (the format before: saved workspaces that set
// dimensions or points without units load so). Properties of the other unit system must stay at
// their defaults (an error names them). An optional Gaussian blur (`blur`, standard deviation
// in noise voxels) softens either kind.
//
// A data-parallel rank (PieceRole) gets the whole noise: with a piece of a volume on `box` the
// box is the whole grid's, so the noise is the same on every rank.
class NoiseVolume : public Processor, public PieceRole {
public:
    explicit NoiseVolume(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    void loaded(const Json& savedProperties) override;
    Json statistics() const override;
    Processor& processor() override { return *this; }

private:
    // The box the noise fills: the input's world box (its frame, corner samples to corner
    // samples), or the properties'.
    struct Box {
        glm::dvec3 origin{0.0}, extent{0.0};
        glm::dmat3 orientation{1.0};
    };
    // The grid, the splats' radii (voxels, per axis) and the halton points.
    struct Sampling {
        glm::ivec3 dims{1};
        glm::dvec3 radius{0.0};
        int points = 0;
    };
    Box noiseBox() const;
    // From the properties of the unit system in use: in world units, cubic voxels of the
    // feature size (halton: radii set per axis so blobs are round in the world).
    Sampling sampling(const Box& box, bool world, bool halton) const;

    enum class Type { White, Halton };
    enum class Units { World, Voxels };
    EnumProperty<Type> type_;
    EnumProperty<Units> units_;
    FloatProperty featureSize_;
    FloatProperty coverage_;
    IntVec3Property dimensions_;
    IntProperty seed_;
    IntProperty points_;
    FloatProperty splatRadius_;
    FloatProperty blur_;
    FloatVec3Property origin_;
    FloatVec3Property size_;
    VolumeInport box_;
    VolumeOutport volume_;
    double milliseconds_ = 0;
    int pointsUsed_ = 0;
};

}  // namespace strata
