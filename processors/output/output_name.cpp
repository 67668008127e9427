#include "output_name.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/network.h"
#include "core/output_file.h"

namespace strata {

std::string writerOutputPath(const Network* network, const std::string& who,
                             const std::string& identifier, const std::string& directory, int frame,
                             const std::string& suffix, const std::string& extension) {
    std::string name = identifier;
    if (frame >= 0) {
        char number[16];
        std::snprintf(number, sizeof number, "_%04d", frame);
        name += number;
    }
    if (suffix.find('/') != std::string::npos)
        throw Error(who + ": suffix '" + suffix + "' names a folder ('/')");
    name += suffix;
    const OutputPlaces& places = OutputPlaces::of(network);
    const std::filesystem::path folder = places.resolve(directory, who + ": directory");
    return places.resolve((folder / (name + extension)).string(), who).string();
}

}  // namespace strata
