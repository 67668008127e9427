#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "data/mesh.h"
#include "vtk_series.h"

namespace strata {

// How a mesh file is read: the point-data array kept as Mesh::scalars (empty: none) and, for a
// .pvd series, the step to read.
struct MeshReadOptions {
    std::string scalarField;
    SeriesTime time;
};

// A mesh file format readMesh reads, chosen by the file's extension: its name, its extensions
// (lower case, with the dot), a line on what it reads, and the reader. The reader throws Error
// "<who>: '<path>': <what>" and must be strict with hostile input (docs/reliability.md);
// readMesh has checked that the file is a readable regular file, and counts its allocations
// against the limit (core/limits.h).
struct MeshFormatInfo {
    std::string name;
    std::vector<std::string> extensions;
    std::string help;
    std::function<std::shared_ptr<Mesh>(const std::string& path, const MeshReadOptions& options,
                                        const std::string& who, SeriesInfo* series)>
        read;
};

// The registry of mesh formats, as VolumeFormats is for volumes: the built-in ones (the VTK
// family of vtk_mesh_reader.h: .vtp, legacy .vtk, .stl, .ply, .obj and the surfaces of the VTK
// XML data sets), and any a plugin module adds from its registration function. MeshSource's
// extension list and description come from it.
class MeshFormats {
public:
    // Throws Error when the name or an extension is taken, or the format has no reader.
    static void add(MeshFormatInfo info);
    static std::vector<MeshFormatInfo> all();
    // The format of an extension (with its dot, any case); none when no format reads it.
    static std::optional<MeshFormatInfo> forExtension(const std::string& extension);
};

// Every extension readMesh accepts, with its dot: those of every registered format.
std::vector<std::string> meshExtensions();

// "VTK XML polydata (.vtp); legacy VTK (.vtk): ...": every format and its extensions, for
// help texts.
std::string meshFormatsHelp();

// Reads a mesh with the format its extension names. Errors: Error "<who>: '<path>': <what>"
// (an extension no format reads names the ones that are read).
std::shared_ptr<Mesh> readMesh(const std::string& path, const MeshReadOptions& options = {},
                               const std::string& who = "MeshSource", SeriesInfo* series = nullptr);

}  // namespace strata
