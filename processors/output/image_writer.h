#pragma once

#include "core/processor.h"
#include "data/roles.h"
#include "io/image_io.h"
#include "output_name.h"
#include "ports/image_port.h"

namespace strata {

// Writes its image to `<output folder>/<directory>/<processor id>.<format>` (or
// `<id>_<frame><suffix>.<format>` with a frame number, for camera paths, and a suffix, for
// parameter sweeps): PNG (8-bit sRGB, straight
// alpha) or EXR (linear float, premultiplied, with the depth as channel Z). The output folder is
// the network's (OutputPlaces); a directory leading outside it is refused. The file is written
// by writeOutputFile, so it is never seen half-written.
class ImageWriter : public Processor, public FrameWriterRole {
public:
    explicit ImageWriter(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }

    // FrameWriterRole
    Processor& processor() override { return *this; }
    IntProperty& frameProperty() override { return naming_.frame(); }
    StringProperty& suffixProperty() override { return naming_.suffix(); }
    void process() override;
    Json statistics() const override;

    // The file the next process() writes (absolute); throws Error when it would lie outside the
    // network's output places.
    std::string outputPath() const;

private:
    EnumProperty<ImageFormat> format_;
    WriterNaming naming_;
    ImageInport image_;
    std::string written_;
};

}  // namespace strata
