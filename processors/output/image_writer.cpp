#include "image_writer.h"

#include <filesystem>

#include "io/image_io.h"

namespace strata {

const ProcessorInfo& ImageWriter::processorInfo() {
    static const ProcessorInfo info{
        "ImageWriter", "Image Writer", "Data Output",
        "Writes an image to <directory>/<id>.png (8-bit sRGB) or .exr (float colour and depth)."};
    return info;
}

ImageWriter::ImageWriter(std::string identifier)
    : Processor(std::move(identifier)),
      format_("format", "Format", {"png", "exr"}, "png",
              "png: 8-bit sRGB with alpha; exr: linear float RGBA plus depth (Z)"),
      directory_("directory", "Directory", "out",
                 "Output folder (created if missing); `strata run --output` overrides it"),
      image_("image", "The image to write") {
    addProperty(format_);
    addProperty(directory_);
    addPort(image_);
}

std::string ImageWriter::outputPath() const {
    const ImageFormat format = imageFormatFromName(format_.get());
    return (std::filesystem::path(directory_.get()) / (identifier() + imageFormatExtension(format)))
        .string();
}

void ImageWriter::process() {
    const std::string path = outputPath();
    std::error_code ec;
    std::filesystem::create_directories(directory_.get(), ec);
    if (ec) {
        throw Error("ImageWriter: cannot create directory '" + directory_.get() + "': " +
                    ec.message());
    }
    writeImage(*image_.getData(), path, imageFormatFromName(format_.get()));
    written_ = path;
}

Json ImageWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty()) j["file"] = written_;
    return j;
}

}  // namespace strata
