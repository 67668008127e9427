#pragma once

#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace strata {

// The geometry of a Wavefront .obj file: positions, optional normals and vertex colours (the
// common "v x y z r g b" extension), and polygons. Strata parses OBJ itself because VTK 9.1's
// vtkOBJReader dereferences out-of-range texture-coordinate indices and crashes (it does so on
// files written by VTK's own vtkOBJWriter).
struct ObjData {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;  // empty, or one per position
    std::vector<glm::vec3> colors;   // empty, or one per position, as written (0..1)
    std::vector<std::vector<std::uint32_t>> polygons;  // indices into positions
    std::size_t lineCount = 0;                         // "l" statements, which meshes do not draw
    std::size_t pointCount = 0;                        // "p" statements, likewise
};

// OBJ normals belong to face corners, Mesh normals to vertices: when every corner names a
// normal, each distinct (position, normal) pair becomes one vertex; otherwise the file's normals
// are dropped and computed later. Texture coordinates, groups and materials are ignored.
// Throws Error("line N: <what>") on malformed statements and out-of-range indices.
ObjData readObjFile(const std::string& path);

}  // namespace strata
