#pragma once

#include <string>
#include <vector>

#include "data/mesh.h"

namespace strata {

// Writes a mesh with its normals (and colours and scalar, where the format holds them) through
// VTK: .vtp (XML polydata, zlib-compressed, binary), .ply (binary), and .stl (binary, encoded
// here). Encoded in memory and written by writeOutputFile (whole or not at all). Errors: "<who>:
// cannot write 'x.vtp': ...".
void writeVtkMesh(const Mesh& mesh, const std::string& path, const std::string& who = "MeshWriter");
std::vector<std::string> vtkMeshWriterExtensions();

}  // namespace strata
