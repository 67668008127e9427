// STL meshes (binary and ASCII) through readMesh: the size check, then VTK's reader.
// Input: the bytes of a .stl file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".stl");
    strata::fuzz::readExpectingErrors([&] { strata::readMesh(path); });
    return 0;
}
