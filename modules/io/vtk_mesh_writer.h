#pragma once

#include <functional>
#include <string>
#include <vector>

#include "data/mesh.h"

namespace strata {

// Writes a mesh with its normals (and colours and scalar, where the format holds them) through
// VTK: .vtp (XML polydata, zlib-compressed, binary), .ply (binary), and .stl (binary, encoded
// here). Encoded in memory and written by writeOutputFile (whole or not at all). Errors: "<who>:
// cannot write 'x.vtp': ...".
// The format is the writer format its extension names (MeshWriterFormats).
void writeVtkMesh(const Mesh& mesh, const std::string& path, const std::string& who = "MeshWriter");

// A mesh file format writeVtkMesh writes: its name, extensions, a line of help and the encoder,
// which returns the whole file's bytes or throws Error "<who>: cannot write '<path>': <what>".
struct MeshWriterFormatInfo {
    std::string name;
    std::vector<std::string> extensions;
    std::string help;
    std::function<std::string(const Mesh& mesh, const std::string& path, const std::string& who)>
        encode;
};

// The registry of mesh writer formats (.vtp, .stl, .ply built in); a plugin module may add one.
// MeshWriter's help texts come from it.
class MeshWriterFormats {
public:
    // Throws Error when the name or an extension is taken, or the format has no encoder.
    static void add(MeshWriterFormatInfo info);
    static std::vector<MeshWriterFormatInfo> all();
};

std::vector<std::string> vtkMeshWriterExtensions();
// "VTK XML polydata (.vtp); ...", for help texts.
std::string meshWriterFormatsHelp();

}  // namespace strata
