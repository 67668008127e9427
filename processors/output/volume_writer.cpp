#include "volume_writer.h"

#include <filesystem>

#include "core/network.h"
#include "io/volume_writer.h"

namespace strata {

const ProcessorInfo& VolumeWriter::processorInfo() {
    // The formats are the writer registry's (io/volume_writer.h) when it is registered.
    static const ProcessorInfo info{"VolumeWriter", "Volume Writer", "Data Output",
                                    "Saves a volume inside the output folder (`strata run "
                                    "--output`), in the format its extension names: " +
                                        volumeWriterFormatsHelp() +
                                        "; VolumeSource reads each back exactly."};
    return info;
}

VolumeWriter::VolumeWriter(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "volume.vti",
            "Output file (" + joinList(volumeWriterExtensions()) +
                "), relative to the output folder; names outside it (and the folders allowed "
                "with --allow-write) are refused"),
      volume_("volume", "The volume to save") {
    addProperty(file_);
    addPort(volume_);
}

void VolumeWriter::process() {
    const std::string who = "VolumeWriter '" + identifier() + "'";
    const std::filesystem::path path =
        OutputPlaces::of(network()).resolve(file_.get(), who + ": file");
    createFoldersFor(path, who);
    writeVolume(*volume_.getData(), path.string(), who);
    written_ = path.string();
}

Json VolumeWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty())
        j["file"] = written_;
    return j;
}

}  // namespace strata
