#include "image_writer.h"

#include <cstdio>
#include <filesystem>

#include "core/network.h"
#include "io/image_io.h"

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
    const ImageFormat format = imageFormatFromName(format_.get());
    std::string name = identifier();
    if (frame_.get() >= 0) {
        char number[16];
        std::snprintf(number, sizeof number, "_%04d", frame_.get());
        name += number;
    }
    const std::string who = "ImageWriter '" + identifier() + "'";
    if (suffix_.get().find('/') != std::string::npos)
        throw Error(who + ": suffix '" + suffix_.get() + "' names a folder ('/')");
    name += suffix_.get();
    const OutputPlaces& places = OutputPlaces::of(network());
    const std::filesystem::path folder = places.resolve(directory_.get(), who + ": directory");
    return places.resolve((folder / (name + imageFormatExtension(format))).string(), who).string();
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
