#include "image_writer.h"

#include "core/output_file.h"
#include "io/image_io.h"
#include "output_name.h"

namespace strata {

const ProcessorInfo& ImageWriter::processorInfo() {
    static const ProcessorInfo info{
        "ImageWriter", "Image Writer", "Data Output",
        "Writes an image to <output folder>/<directory>/<id>.png (8-bit sRGB) or .exr (float "
        "colour and depth)."};
    return info;
}

ImageWriter::ImageWriter(std::string identifier)
    : Processor(std::move(identifier)),
      format_("format", "Format", {"png", "exr"}, "png",
              "png: 8-bit sRGB with alpha; exr: linear float RGBA plus depth (Z)"),
      directory_("directory", "Directory", ".",
                 "Folder inside the output folder (`strata run --output`, default out/), created "
                 "if missing; names outside the output folder are refused"),
      frame_("frame", "Frame", -1, -1, 9999999,
             "Frame number of an animation: writes <id>_<frame, 4 digits>.<format>; -1 for none"),
      suffix_("suffix", "Suffix", "",
              "Appended to the file name, after the frame number (strata run --sweep sets it "
              "to the swept values); no '/'"),
      image_("image", "The image to write") {
    addProperty(format_);
    addProperty(directory_);
    addProperty(frame_);
    addProperty(suffix_);
    addPort(image_);
}

std::string ImageWriter::outputPath() const {
    return writerOutputPath(network(), "ImageWriter '" + identifier() + "'", identifier(),
                            directory_.get(), frame_.get(), suffix_.get(),
                            imageFormatExtension(imageFormatFromName(format_.get())));
}

void ImageWriter::process() {
    const std::string path = outputPath();
    const std::string who = "ImageWriter '" + identifier() + "'";
    createFoldersFor(path, who);
    writeImage(*image_.getData(), path, imageFormatFromName(format_.get()), who);
    written_ = path;
}

Json ImageWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty())
        j["file"] = written_;
    return j;
}

}  // namespace strata
