#pragma once

#include "core/processor.h"
#include "ports/image_port.h"

namespace strata {

// Writes its image to `<directory>/<processor id>.<format>` (or `<id>_<frame>.<format>` with
// a frame number, for camera paths): PNG (8-bit sRGB, straight alpha)
// or EXR (linear float, premultiplied, with the depth as channel Z). The file is written to a
// temporary name and renamed, so it is never seen half-written.
class ImageWriter : public Processor {
public:
    explicit ImageWriter(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

    // The file the next process() writes.
    std::string outputPath() const;

private:
    OptionProperty format_;
    StringProperty directory_;
    IntProperty frame_;
    ImageInport image_;
    std::string written_;
};

}  // namespace strata
