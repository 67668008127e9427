#pragma once

#include "algorithm/lic.h"
#include "core/processor.h"
#include "data/roles.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/timer_query.h"
#include "ports/volume_port.h"

namespace strata {

// 3D line integral convolution on the GPU (glsl/lic/lic.comp, one invocation per output voxel;
// modules/algorithm/lic.h is its double-precision reference and defines the spaces). For every
// output voxel a streamline is traced forward and backward through the vector volume (Euler or
// RK4, fixed step), the noise volume is sampled along it in the vector volume's normalised box,
// and the kernel-weighted mean is stored.
//
// Lengths: with `units` world (the default) the streamline is `length` data units each way in
// steps of at most `step` data units, whatever the grid; with units voxels it is `steps` steps
// of `stepLength` vector voxels (the format before world units: saved workspaces that set
// stepLength or steps without units load so, and with contrast none). Properties of the other
// unit system must stay at their defaults (an error names them), so none is silently ignored.
//
// Contrast: `normalize` (the default) makes the streaks' contrast independent of the kernel
// (licApplyContrast in lic.h: the mean of n samples has 1/sqrt(n) of their contrast);
// `none` keeps the plain mean, as the paper does.
//
// Output: two float32 components per voxel, (LIC intensity, speed in data units), over the
// vector volume's box, so a transfer function can colour by intensity and hide still regions.
// Where the speed is at or below `minSpeed` the intensity is 0 (empty) and traces stop there.
// NaN/Inf vectors count as zero (no flow); huge magnitudes are scaled before they reach floats.
//
// The result is cached like every processor output: it is recomputed only when the vectors,
// the noise or a LIC property change, never for a camera or transfer-function change downstream.
//
// A data-parallel rank (PieceRole) computes only the output voxels its region needs, from its
// piece of the vectors (the region grown by the streamline's length and two vector voxels) and
// the whole noise; the top speed and the contrast statistics are the whole field's, agreed by
// the ranks (PieceAgreement), and the output grid is the whole one's, so every rank's voxels
// are those of one process (to the float rounding of the shifted indices).
class LicVolume : public Processor, public PieceRole {
public:
    explicit LicVolume(std::string identifier);
    ~LicVolume() override;

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override;
    void process() override;
    void loaded(const Json& savedProperties) override;
    Json statistics() const override { return statistics_; }

    Processor& processor() override { return *this; }
    double inputReach(double voxel) const override;
    void setRegion(const std::optional<Bounds>& region) override;
    void setAgreement(PieceAgreement* agreement) override { agreement_ = agreement; }

private:
    // The integration's parameters from the properties of the unit system in use; throws
    // Error when one of the other system's is set.
    LicParameters parameters() const;

    EnumProperty<LicIntegrator> integrator_;
    EnumProperty<LicMetric> units_;
    FloatProperty length_;
    FloatProperty step_;
    FloatProperty stepLength_;
    IntProperty steps_;
    EnumProperty<LicKernel> kernel_;
    BoolProperty normalize_;
    EnumProperty<LicContrast> contrast_;
    FloatProperty contrastDeviation_;
    FloatProperty minSpeed_;
    FloatProperty scale_;
    VolumeInport vectors_;
    VolumeInport noise_;
    VolumeOutport volume_;

    std::optional<Bounds> region_;
    PieceAgreement* agreement_ = nullptr;
    gl::Program program_;
    gl::TimerQuery timer_;
    Json statistics_ = Json::object();
};

}  // namespace strata
