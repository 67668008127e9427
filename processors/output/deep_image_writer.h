#pragma once

#include "core/processor.h"
#include "data/roles.h"
#include "output_name.h"
#include "ports/deep_image_port.h"

namespace strata {

// Writes a deep image (HybridCompositor's `deep` outport) to
// `<output folder>/<directory>/<processor id>[_<frame>]<suffix>.exr` as a deep scanline
// OpenEXR (io/deep_exr.h): per pixel its samples front to back, premultiplied R, G, B, A and the
// ray-depth interval Z, ZBack (Z == ZBack for fragments and opaque surfaces; volume samples span
// the ray steps they hold). Flattening the file with "over" (oiiotool --flatten, Nuke's
// DeepToImage) gives the compositor's image without its background. Like ImageWriter the file
// is written by writeOutputFile, never seen half-written, and only inside the output places.
class DeepImageWriter : public Processor, public FrameWriterRole {
public:
    explicit DeepImageWriter(std::string identifier);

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
    WriterNaming naming_;
    DeepImageInport deep_;
    std::string written_;
    std::size_t samples_ = 0;
};

}  // namespace strata
