#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"

namespace strata {

// Reads a triangle mesh (.vtp, .vtk polydata, .stl, .ply, .obj); polygons are triangulated and
// normals computed when the file has none.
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
    MeshOutport mesh_;
};

}  // namespace strata
