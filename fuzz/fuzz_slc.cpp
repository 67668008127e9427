// VolVis SLC volumes (raw and run-length encoded slices, the icon) through readVolume.
// Input: the bytes of a .slc file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/volume_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".slc");
    strata::fuzz::readExpectingErrors([&] { strata::readVolume(path, ""); });
    return 0;
}
