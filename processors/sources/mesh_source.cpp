#include "mesh_source.h"

#include "io/mesh_reader.h"

namespace strata {

const ProcessorInfo& MeshSource::processorInfo() {
    // The formats are the mesh registry's (io/mesh_reader.h) when the processor is registered.
    static const ProcessorInfo info{
        "MeshSource", "Mesh Source", "Data Input",
        "Reads a mesh as triangles with vertex normals: " + meshFormatsHelp() +
            "; and any format a plugin module registers."};
    return info;
}

MeshSource::MeshSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "Mesh file, relative to the workspace or on the data search path",
            meshExtensions()),
      scalarField_("scalarField", "Scalar field", "",
                   "Point-data array kept as the mesh's scalar (for colouring); empty for none"),
      timeMode_("timeMode", "Time mode", seriesTimeModes(), SeriesTime::Mode::Index,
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
    const SeriesTime time{timeMode_.value(), time_.get()};
    // As VolumeSource: a new time that selects the step already read keeps the mesh.
    const std::string stamp = sourceReadStamp(path, time, "MeshSource") + '\n' + scalarField_.get();
    if (stamp == readStamp_ && mesh_.getData())
        return;
    readStamp_.clear();
    series_ = {};
    mesh_.setData(readMesh(path, {scalarField_.get(), time}, "MeshSource", &series_));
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
