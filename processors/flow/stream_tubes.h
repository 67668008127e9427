#pragma once

#include "algorithm/streamlines.h"
#include "core/processor.h"
#include "data/data_properties.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata {

// Stream lines of a vector volume swept into tube meshes, coloured by speed or by another
// scalar (modules/algorithm/streamlines.h). Seeds are random (seeded, reproducible) either
// inside the mask |v| > minSpeed or on a plane; lines are integrated in world space with
// adaptive RK4 up to `maxLength` each way and end where they leave the volume or the flow drops
// to minSpeed. Vertex colours come from `colorMap` at the local speed (data units) or, with a
// volume on `scalars` (wall shear stress, pressure), at that volume's value at the point
// (trilinear in its own grid); the mesh scalar holds the same value, so MeshAppearance can
// re-map it.
class StreamTubes : public Processor {
public:
    explicit StreamTubes(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override { return statistics_; }

private:
    // The seeds on the plane or in the mask, with a warning when fewer than asked fit.
    std::vector<glm::dvec3> placeSeeds(const VectorField& field);
    // The integration's step control, in units of the smallest voxel spacing `voxel`.
    StreamlineParameters streamlineParameters(double voxel) const;

    enum class Seeding { Mask, Plane };
    EnumProperty<Seeding> seeding_;
    IntProperty seedCount_;
    IntProperty seed_;
    FloatProperty minSpeed_;
    FloatVec3Property planePoint_;
    FloatVec3Property planeNormal_;
    EnumProperty<StreamlineDirection> direction_;
    FloatProperty maxLength_;
    FloatProperty tolerance_;
    FloatProperty radius_;
    IntProperty sides_;
    BoolProperty caps_;
    TransferFunctionProperty colorMap_;
    VolumeInport vectors_;
    VolumeInport scalars_;
    MeshOutport mesh_;
    Json statistics_ = Json::object();
};

}  // namespace strata
