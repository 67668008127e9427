// VTK XML unstructured grids through readVolume (resampled onto a grid, cell and point data)
// and readVtkMesh (their outer surface).
// Input: the bytes of a .vtu file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/volume_reader.h"
#include "io/vtk_mesh_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".vtu");
    strata::VolumeReadOptions cells;
    cells.field = "c";
    cells.resolution = {6, 5, 4};
    strata::fuzz::readExpectingErrors([&] { strata::readVolume(path, cells); });
    strata::VolumeReadOptions points;
    points.resolution = {4, 4, 4};
    strata::fuzz::readExpectingErrors([&] { strata::readVolume(path, points); });
    strata::fuzz::readExpectingErrors([&] { strata::readVtkMesh(path); });
    return 0;
}
