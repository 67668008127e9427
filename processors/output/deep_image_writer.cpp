#include "deep_image_writer.h"

#include "core/output_file.h"
#include "io/deep_exr.h"
#include "output_name.h"

namespace strata {

const ProcessorInfo& DeepImageWriter::processorInfo() {
    static const ProcessorInfo info{
        "DeepImageWriter", "Deep Image Writer", "Data Output",
        "Writes a deep image (HybridCompositor deep) to <output folder>/<directory>/<id>.exr: "
        "an OpenEXR deep scanline image, each pixel's fragments and volume segments as samples "
        "with premultiplied R, G, B, A, Z and ZBack."};
    return info;
}

DeepImageWriter::DeepImageWriter(std::string identifier)
    : Processor(std::move(identifier)),
      directory_("directory", "Directory", ".",
                 "Folder inside the output folder (`strata run --output`, default out/), created "
                 "if missing; names outside the output folder are refused"),
      frame_("frame", "Frame", -1, -1, 9999999,
             "Frame number of an animation: writes <id>_<frame, 4 digits>.exr; -1 for none"),
      suffix_("suffix", "Suffix", "",
              "Appended to the file name, after the frame number (strata run --sweep sets it "
              "to the swept values); no '/'"),
      deep_("deep", "The deep image to write (HybridCompositor deep)") {
    addProperty(directory_);
    addProperty(frame_);
    addProperty(suffix_);
    addPort(deep_);
}

std::string DeepImageWriter::outputPath() const {
    return writerOutputPath(network(), "DeepImageWriter '" + identifier() + "'", identifier(),
                            directory_.get(), frame_.get(), suffix_.get(), ".exr");
}

void DeepImageWriter::process() {
    const std::string path = outputPath();
    const std::string who = "DeepImageWriter '" + identifier() + "'";
    createFoldersFor(path, who);
    const DeepImage& image = *deep_.getData();
    writeDeepExr(image, path, who);
    written_ = path;
    samples_ = image.samples.size();
}

Json DeepImageWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty()) {
        j["file"] = written_;
        j["samples"] = samples_;
    }
    return j;
}

}  // namespace strata
