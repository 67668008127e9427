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
      format_("format", "Format", {{ImageFormat::Png, "png"}, {ImageFormat::Exr, "exr"}},
              ImageFormat::Png,
              "png: 8-bit sRGB with alpha; exr: linear float RGBA plus depth (Z)"),
      image_("image", "The image to write") {
    addProperty(format_);
    for (Property* p : naming_.properties())
        addProperty(*p);
    addPort(image_);
}

std::string ImageWriter::outputPath() const {
    return naming_.outputPath(*this, "ImageWriter '" + identifier() + "'",
                              imageFormatExtension(format_.value()));
}

void ImageWriter::process() {
    const std::string path = outputPath();
    const std::string who = "ImageWriter '" + identifier() + "'";
    createFoldersFor(path, who);
    writeImage(*image_.getData(), path, format_.value(), who);
    written_ = path;
}

Json ImageWriter::statistics() const {
    Json j = Json::object();
    if (!written_.empty())
        j["file"] = written_;
    return j;
}

}  // namespace strata
