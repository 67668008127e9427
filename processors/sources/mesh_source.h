#pragma once

#include "core/processor.h"
#include "io/vtk_series.h"
#include "ports/mesh_port.h"

namespace strata {

// Reads a triangle mesh (.vtp, .vtk polydata, .stl, .ply, .obj), or the outer surface of a VTK
// XML grid (.vtu, .pvtu, .vtr, .vts, .pvti, .pvtp, .vtm; a .pvd series at the step `time`
// picks); polygons are triangulated and normals computed when the file has none.
class MeshSource : public Processor {
public:
    explicit MeshSource(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    FilePathProperty file_;
    StringProperty scalarField_;
    EnumProperty<SeriesTime::Mode> timeMode_;
    FloatProperty time_;
    MeshOutport mesh_;
    SeriesInfo series_;
    std::string readStamp_;  // sourceReadStamp of the mesh on the outport, and the field
};

}  // namespace strata
