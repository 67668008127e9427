#pragma once

#include <string>
#include <vector>

#include "core/property.h"

namespace strata {

class Network;
class Processor;

// The file an image writer writes: `<output folder>/<directory>/<id>[_<frame>]<suffix><ext>`
// (frame: 4 digits, none when negative), resolved against the network's output places; throws
// Error "<who>: ..." for a suffix naming a folder or a name outside the output places.
std::string writerOutputPath(const Network* network, const std::string& who,
                             const std::string& identifier, const std::string& directory, int frame,
                             const std::string& suffix, const std::string& extension);

// The file-naming properties every frame writer has, declared once with their help texts:
// directory, frame and suffix (the FrameWriterRole's frame and suffix). They stay plain
// properties of the writer, so saved workspaces and `--set writer.frame=3` are unchanged.
class WriterNaming {
public:
    WriterNaming();
    // Directory, frame and suffix, in the order the owner adds them.
    std::vector<Property*> properties() { return {&directory_, &frame_, &suffix_}; }
    IntProperty& frame() { return frame_; }
    StringProperty& suffix() { return suffix_; }
    // writerOutputPath for `owner` with these properties: the file it writes next.
    std::string outputPath(const Processor& owner, const std::string& who,
                           const std::string& extension) const;

private:
    StringProperty directory_;
    IntProperty frame_;
    StringProperty suffix_;
};

}  // namespace strata
