#pragma once

#include "core/processor.h"
#include "data/data_properties.h"
#include "data/roles.h"
#include "data/volume_style.h"
#include "ports/volume_port.h"

namespace strata {

// Sets how HybridCompositor ray casts a volume: the transfer function (data value -> colour and
// opacity per reference length, see data/volume_style.h), the sampling rate, an opacity scale,
// gradient shading, and for vector volumes the scalar to show (magnitude or a component).
// The voxels pass through unchanged, with the style attached.
class VolumeAppearance : public Processor, public PieceRole {
public:
    explicit VolumeAppearance(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;

    // Pointwise, and its style has its own value range, so a renderer may take its pieces
    // (PieceRole).
    Processor& processor() override { return *this; }
    bool stylesVolumes() const override { return true; }

private:
    TransferFunctionProperty transferFunction_;
    FloatProperty samplingRate_;
    FloatProperty opacityScale_;
    BoolProperty shading_;
    EnumProperty<VolumeStyle::Scalar> scalar_;
    VolumeInport input_;
    VolumeOutport output_;
};

}  // namespace strata
