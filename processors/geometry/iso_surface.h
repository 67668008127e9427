#pragma once

#include <memory>

#include "core/processor.h"
#include "data/roles.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata {

// Iso-surface extraction with VTK's flying edges. The surface is computed in the volume's index
// space and carried into the world with the volume's spacing, origin and orientation; vertex
// normals come from the volume gradient (or from the triangles).
//
// Several surfaces at once: `isoValue` plus every value in `moreIsoValues`, into one mesh whose
// vertex scalar is the iso value of its surface (MeshAppearance can colour by it; a single
// surface has no scalars). Multi-
// component volumes give one `component`. NaN/Inf voxels count as below every iso value (empty),
// so no vertex is ever NaN. Where an iso value equals grid values exactly, flying edges puts
// several vertices on one grid point; they are welded into one and the zero-area triangles
// between them dropped, so the surface stays connected.
class IsoSurface : public Processor, public PieceRole {
public:
    explicit IsoSurface(std::string identifier);
    ~IsoSurface() override;

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

    // On a piece of a volume (PieceRole) it triangulates the piece: the cells inside the
    // region, and the gradients of their corners, need two voxels beyond it.
    Processor& processor() override { return *this; }
    double inputReach(double voxel) const override { return 2.0 * voxel; }

private:
    FloatProperty isoValue_;
    FloatListProperty moreIsoValues_;
    IntProperty component_;
    enum class Normals { Gradient, Triangles };
    EnumProperty<Normals> normals_;
    VolumeInport volume_;
    MeshOutport mesh_;
    std::size_t welded_ = 0;
    std::size_t droppedTriangles_ = 0;
    // The VTK image of the last input, kept while the input stays the same: a new iso value
    // then costs only the extraction (VTK also keeps the scalar range it computed).
    struct ImageCache;
    std::unique_ptr<ImageCache> cache_;
};

}  // namespace strata
