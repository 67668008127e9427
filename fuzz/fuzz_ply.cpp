// PLY meshes through readVtkMesh and Strata's own PLY reader (ply_reader), which replaced
// vtkPLYReader after this target found it crashing on malformed files.
// Input: the bytes of a .ply file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/vtk_mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".ply");
    strata::fuzz::readExpectingErrors([&] { strata::readVtkMesh(path); });
    return 0;
}
