// PLY meshes through readVtkMesh: Strata's pre-check (ply_check), then VTK's PLY reader, which the
// pre-check exists to protect: a crash inside VTK here means the check let a bad file through.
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
