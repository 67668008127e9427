#include "mesh_source.h"

#include "io/vtk_mesh_reader.h"

namespace strata {

const ProcessorInfo& MeshSource::processorInfo() {
    static const ProcessorInfo info{
        "MeshSource", "Mesh Source", "Data Input",
        "Reads a surface mesh (.vtp, .vtk, .stl, .ply, .obj) as triangles with vertex normals."};
    return info;
}

MeshSource::MeshSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "Mesh file, relative to the workspace or on the data search path",
            vtkMeshExtensions()),
      scalarField_("scalarField", "Scalar field", "",
                   "Point-data array kept as the mesh's scalar (for colouring); empty for none"),
      mesh_("mesh", "The mesh in world coordinates") {
    addProperty(file_);
    addProperty(scalarField_);
    addPort(mesh_);
}

void MeshSource::process() { mesh_.setData(readVtkMesh(file_.resolve(), scalarField_.get())); }

Json MeshSource::statistics() const {
    Json j = Json::object();
    if (const auto& m = mesh_.getData()) {
        j["vertices"] = m->positions.size();
        j["triangles"] = m->triangles.size();
    }
    return j;
}

}  // namespace strata
