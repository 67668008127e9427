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
      deep_("deep", "The deep image to write (HybridCompositor deep)") {
    for (Property* p : naming_.properties())
        addProperty(*p);
    addPort(deep_);
}

std::string DeepImageWriter::outputPath() const {
    return naming_.outputPath(*this, "DeepImageWriter '" + identifier() + "'", ".exr");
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
