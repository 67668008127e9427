#include "mesh_reader.h"

#include "format_registry.h"
#include "reader_support.h"
#include "vtk_mesh_reader.h"

namespace strata {
namespace {

FormatRegistry<MeshFormatInfo>& registry() {
    // Never destroyed: modules may read it at exit. The built-in formats are the VTK family's;
    // another built-in format is one entry here (or MeshFormats::add from a module).
    static auto* instance =
        new FormatRegistry<MeshFormatInfo>("mesh format", "reader", "read", vtkMeshFormats());
    return *instance;
}

}  // namespace

void MeshFormats::add(MeshFormatInfo info) {
    const bool hasReader = static_cast<bool>(info.read);
    registry().add(std::move(info), hasReader);
}

std::vector<MeshFormatInfo> MeshFormats::all() {
    return registry().all();
}

std::optional<MeshFormatInfo> MeshFormats::forExtension(const std::string& extension) {
    return registry().forExtension(extension);
}

std::vector<std::string> meshExtensions() {
    return registry().extensions();
}

std::string meshFormatsHelp() {
    return registry().help();
}

std::shared_ptr<Mesh> readMesh(const std::string& path, const MeshReadOptions& options,
                               const std::string& who, SeriesInfo* series) {
    checkReadableFile(path, meshExtensions(), who);
    const auto format = MeshFormats::forExtension(lowerExtension(path));
    if (!format)  // checkReadableFile refuses unknown extensions; a format may not vanish
        throw Error(who + ": '" + path + "': no mesh format reads it");
    return guardAllocations(path, who, [&] { return format->read(path, options, who, series); });
}

}  // namespace strata
