#include "mesh_writer.h"

#include <filesystem>

#include "core/network.h"
#include "io/vtk_mesh_writer.h"

namespace strata {

const ProcessorInfo& MeshWriter::processorInfo() {
    static const ProcessorInfo info{
        "MeshWriter", "Mesh Writer", "Data Output",
        "Saves a mesh as .vtp, .stl or .ply; relative names are relative to the workspace."};
    return info;
}

MeshWriter::MeshWriter(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "mesh.vtp",
            "Output file (.vtp, .stl or .ply), relative to the workspace's folder"),
      mesh_("mesh", "The mesh to save") {
    addProperty(file_);
    addPort(mesh_);
}

void MeshWriter::process() {
    std::filesystem::path path(file_.get());
    if (path.is_relative() && network() && !network()->searchPath().workspaceDirectory().empty()) {
        path = network()->searchPath().workspaceDirectory() / path;
    }
    path = path.lexically_normal();
    writeVtkMesh(*mesh_.getData(), path.string());
    written_ = path.string();
}

Json MeshWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty()) j["file"] = written_;
    return j;
}

}  // namespace strata
