#pragma once

#include "core/processor.h"
#include "ports/volume_port.h"

namespace strata {

// Noise for 3D LIC, at a resolution of its own (independent of the flow data; LicVolume samples
// it in the vector volume's normalised box). Output: a float32 scalar volume whose corner
// samples sit at `origin` and `origin + size` (spacing size / (dimensions - 1); the unit cube
// by default).
//   white:  uniform values in [0, 1), reproducible per seed (modules/algorithm/noise.h).
//   halton: sparse noise (the paper's Fig. 5b): `points` points of the Halton sequence in bases
//           2, 3, 5, each splatted as a soft blob of `splatRadius` voxels.
// An optional Gaussian blur (`blur`, standard deviation in voxels) softens either kind.
class NoiseVolume : public Processor {
public:
    explicit NoiseVolume(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    OptionProperty type_;
    IntVec3Property dimensions_;
    IntProperty seed_;
    IntProperty points_;
    FloatProperty splatRadius_;
    FloatProperty blur_;
    FloatVec3Property origin_;
    FloatVec3Property size_;
    VolumeOutport volume_;
    double milliseconds_ = 0;
};

}  // namespace strata
