#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata {

// Iso-surface extraction with VTK's flying edges. The surface is computed in the volume's index
// space and carried into the world with the volume's spacing, origin and orientation; vertex
// normals come from the volume gradient (or from the triangles).
class IsoSurface : public Processor {
public:
    explicit IsoSurface(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    FloatProperty isoValue_;
    OptionProperty normals_;
    VolumeInport volume_;
    MeshOutport mesh_;
};

}  // namespace strata
