#pragma once

#include <string>

namespace strata {

class Network;

// The file an image writer writes: `<output folder>/<directory>/<id>[_<frame>]<suffix><ext>`
// (frame: 4 digits, none when negative), resolved against the network's output places; throws
// Error "<who>: ..." for a suffix naming a folder or a name outside the output places.
std::string writerOutputPath(const Network* network, const std::string& who,
                             const std::string& identifier, const std::string& directory, int frame,
                             const std::string& suffix, const std::string& extension);

}  // namespace strata
