#include "volume_appearance.h"

#include "render/volume_raycaster.h"

namespace strata {

const ProcessorInfo& VolumeAppearance::processorInfo() {
    static const ProcessorInfo info{
        "VolumeAppearance", "Volume Appearance", "Volume",
        "Sets how a volume is ray cast: transfer function, sampling rate, opacity scale, "
        "gradient shading and, for vector volumes, the scalar to show (magnitude or a "
        "component)."};
    return info;
}

static TransferFunction whiteRamp() {
    TransferFunction tf;
    tf.range = {0.0, 1.0};
    tf.points = {{0.0, {1.0, 1.0, 1.0, 0.0}}, {1.0, {1.0, 1.0, 1.0, 1.0}}};
    return tf;
}

static std::vector<EnumProperty<VolumeStyle::Scalar>::Choice> scalarChoices() {
    std::vector<EnumProperty<VolumeStyle::Scalar>::Choice> choices;
    for (std::size_t i = 0; i < kVolumeScalarNames.size(); ++i)
        choices.push_back(
            {static_cast<VolumeStyle::Scalar>(i), std::string(kVolumeScalarNames[i])});
    return choices;
}

VolumeAppearance::VolumeAppearance(std::string identifier)
    : Processor(std::move(identifier)),
      transferFunction_("transferFunction", "Transfer function", whiteRamp(),
                        "Data value -> colour and opacity; the opacity is that of one reference "
                        "length (about one voxel) of material; `range` is the interval the "
                        "lookup table covers (values outside take its end colours)"),
      samplingRate_("samplingRate", "Sampling rate", 2.0, 0.01, 64.0,
                    "Ray steps per reference length (about one voxel); the opacity is corrected "
                    "for the step, so this trades time for accuracy, not for brightness"),
      opacityScale_("opacityScale", "Opacity scale", 1.0, 0.0, 1000.0,
                    "Multiplies the extinction: 2 makes the material twice as dense"),
      shading_("shading", "Shading", false,
               "Blinn-Phong headlight on the gradient (central differences), with the meshes' "
               "constants"),
      scalar_("scalar", "Scalar", scalarChoices(), VolumeStyle::Scalar::Value,
              "What is shown: the value of a scalar volume, or for vector volumes the "
              "magnitude or the x, y or z component"),
      input_("input", "The volume to style"),
      output_("output", "The same voxels with the style attached") {
    addProperty(transferFunction_);
    addProperty(samplingRate_);
    addProperty(opacityScale_);
    addProperty(shading_);
    addProperty(scalar_);
    addPort(input_);
    addPort(output_);
}

void VolumeAppearance::process() {
    const auto in = input_.getData();
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction = transferFunction_.get();
    style->samplingRate = samplingRate_.get();
    style->opacityScale = opacityScale_.get();
    style->shading = shading_.get();
    // The option property only holds known names.
    style->scalar = scalar_.value();
    checkSampledScalar(*in, style->scalar, "VolumeAppearance '" + identifier() + "': the volume");
    auto out = std::make_shared<Volume>(*in);
    out->style = std::move(style);
    output_.setData(std::move(out));
}

}  // namespace strata
