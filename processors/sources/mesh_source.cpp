#include "mesh_source.h"

#include "io/vtk_mesh_reader.h"

namespace strata {

const ProcessorInfo& MeshSource::processorInfo() {
    static const ProcessorInfo info{
        "MeshSource", "Mesh Source", "Data Input",
        "Reads a surface mesh (.vtp, .vtk, .stl, .ply, .obj), or the outer surface of a VTK XML "
        "grid (.vtu/.pvtu/.vtr/.vts/.pvti/.pvtp/.vtm, a .pvd series at the time picked), as "
        "triangles with vertex normals."};
    return info;
}

MeshSource::MeshSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "Mesh file, relative to the workspace or on the data search path",
            vtkMeshExtensions()),
      scalarField_("scalarField", "Scalar field", "",
                   "Point-data array kept as the mesh's scalar (for colouring); empty for none"),
      timeMode_("timeMode", "Time mode", {"index", "value"}, "index",
                "How `time` picks the step of a .pvd series: 'index' (0 is the first step) or "
                "'value' (the last step at or before that time)"),
      time_("time", "Time", 0.0, -1e300, 1e300,
            "The step of a .pvd series to read, as an index or a time value (timeMode); "
            "other files ignore it"),
      mesh_("mesh", "The mesh in world coordinates") {
    addProperty(file_);
    addProperty(scalarField_);
    addProperty(timeMode_);
    addProperty(time_);
    addPort(mesh_);
}

void MeshSource::process() {
    const std::string path = file_.resolve();
    const SeriesTime time{seriesTimeMode(timeMode_.get()), time_.get()};
    // As VolumeSource: a new time that selects the step already read keeps the mesh.
    const std::string stamp = sourceReadStamp(path, time, "MeshSource") + '\n' + scalarField_.get();
    if (stamp == readStamp_ && mesh_.getData())
        return;
    readStamp_.clear();
    series_ = {};
    mesh_.setData(readVtkMesh(path, scalarField_.get(), "MeshSource", time, &series_));
    readStamp_ = stamp;
}

Json MeshSource::statistics() const {
    Json j = Json::object();
    if (const auto& m = mesh_.getData()) {
        j["vertices"] = m->positions.size();
        j["triangles"] = m->triangles.size();
    }
    if (series_.steps > 0) {
        j["series"] = {{"steps", series_.steps},
                       {"step", series_.step},
                       {"time", series_.time},
                       {"file", series_.file}};
    }
    return j;
}

}  // namespace strata
