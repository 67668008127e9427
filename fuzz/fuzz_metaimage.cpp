// MetaImage volumes with LOCAL data through readVolume: Strata's header check, then VTK's reader.
// Input: the bytes of a .mha file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/volume_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".mha");
    strata::fuzz::readExpectingErrors([&] { strata::readVolume(path, ""); });
    return 0;
}
