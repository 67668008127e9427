#include "output_name.h"

#include <cstdio>
#include <filesystem>

#include "core/error.h"
#include "core/network.h"
#include "core/output_file.h"
#include "core/processor.h"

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

WriterNaming::WriterNaming()
    : directory_("directory", "Directory", ".",
                 "Folder inside the output folder (`strata run --output`, default out/), created "
                 "if missing; names outside the output folder are refused"),
      frame_("frame", "Frame", -1, -1, 9999999,
             "Frame number of an animation: writes <id>_<frame, 4 digits> and the extension; "
             "-1 for none"),
      suffix_("suffix", "Suffix", "",
              "Appended to the file name, after the frame number (strata run --sweep sets it "
              "to the swept values); no '/'") {}

std::string WriterNaming::outputPath(const Processor& owner, const std::string& who,
                                     const std::string& extension) const {
    return writerOutputPath(owner.network(), who, owner.identifier(), directory_.get(),
                            frame_.get(), suffix_.get(), extension);
}

}  // namespace strata
