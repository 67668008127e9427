#include "mesh_writer.h"

#include <filesystem>

#include "core/network.h"
#include "io/vtk_mesh_writer.h"

namespace strata {

const ProcessorInfo& MeshWriter::processorInfo() {
    // The formats are the writer registry's (io/vtk_mesh_writer.h) when it is registered.
    static const ProcessorInfo info{"MeshWriter", "Mesh Writer", "Data Output",
                                    "Saves a mesh inside the output folder (`strata run "
                                    "--output`), in the format its extension names: " +
                                        meshWriterFormatsHelp() + "."};
    return info;
}

MeshWriter::MeshWriter(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "mesh.vtp",
            "Output file (" + joinList(vtkMeshWriterExtensions()) +
                "), relative to the output folder; names outside it (and the folders allowed with "
                "--allow-write) are refused"),
      mesh_("mesh", "The mesh to save") {
    addProperty(file_);
    addPort(mesh_);
}

void MeshWriter::process() {
    const std::string who = "MeshWriter '" + identifier() + "'";
    const std::filesystem::path path =
        OutputPlaces::of(network()).resolve(file_.get(), who + ": file");
    createFoldersFor(path, who);
    writeVtkMesh(*mesh_.getData(), path.string(), who);
    written_ = path.string();
}

Json MeshWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty())
        j["file"] = written_;
    return j;
}

}  // namespace strata
