// PNG images through readImage (OpenImageIO).
// Input: the bytes of a .png file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/image_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = strata::fuzz::writeInput(data, size, ".png");
    strata::fuzz::readExpectingErrors([&] { strata::readImage(path); });
    return 0;
}
