#pragma once

#include "algorithm/electrostatics.h"
#include "core/processor.h"
#include "gl/shader.h"
#include "gl/timer_query.h"
#include "ports/molecule_port.h"
#include "ports/volume_port.h"

namespace strata {

// The signed electrostatic potential of a molecule's atom charges (PQR) on a regular grid
// around it: Coulomb in a uniform dielectric, Debye-Hückel screened at an ionic strength
// (0.15 M by default, physiological; 0 turns screening off) or a given Debye length, clamped at the
// atom radii so it stays finite, optionally cut off with a smooth switch (formula, units and
// error bound in algorithm/electrostatics.h). Computed by a compute shader
// (glsl/molecule/potential.comp, atoms in a shader storage buffer, cell lists with a cutoff) or,
// for checking, by the double-precision CPU reference. Output: a float32 scalar volume in kT/e
// or V whose world frame is the molecule's (Å).
class ChargeVolume : public Processor {
public:
    explicit ChargeVolume(std::string identifier);
    ~ChargeVolume() override;

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void initializeResources() override;
    void process() override;
    Json statistics() const override { return statistics_; }

    // More voxels than this is an error (a 256^3 float volume is 64 MiB).
    static constexpr std::size_t kMaxVoxels = std::size_t(256) * 256 * 256;

private:
    const gl::Program& program(bool cutoff, bool screened);
    // The potential's parameters from the properties.
    PotentialParameters parameters() const;
    // The potential on the grid with the compute shader, into `out` (the grid's voxels).
    void potentialOnGpu(const std::vector<PointCharge>& charges, const Molecule& molecule,
                        const PotentialGrid& grid, const PotentialParameters& params, float* out);

    FloatProperty spacing_;
    FloatProperty padding_;
    FloatProperty dielectric_;
    FloatProperty ionicStrength_;
    FloatProperty debyeLength_;
    FloatProperty cutoff_;
    FloatProperty minimumRadius_;
    enum class Device { Gpu, Cpu };
    EnumProperty<PotentialUnit> unit_;
    EnumProperty<Device> device_;
    MoleculeInport input_;
    VolumeOutport volume_;

    gl::ProgramCache programs_;
    gl::GpuTimers timers_;
    Json statistics_ = Json::object();
};

}  // namespace strata
