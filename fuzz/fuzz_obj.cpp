// Wavefront OBJ meshes through readVtkMesh: Strata's OBJ parser, then triangulation and normals.
// Input: the bytes of a .obj file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/vtk_mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".obj");
    strata::fuzz::readExpectingErrors([&] { strata::readVtkMesh(path); });
    return 0;
}
