#pragma once

#include "core/processor.h"
#include "data/data_properties.h"
#include "ports/fragment_list_port.h"
#include "ports/image_port.h"

namespace strata {

// Draws a legend over an image: a colour bar of a colour map (link it to the transfer function
// it explains) with a title, its units and tick labels at evenly spaced values from the low to
// the high end of the map's range, in a corner of the image; optionally an orientation triad
// (the world's x, y and z axes as the camera of the connected fragment list sees them). Text is
// rasterised by FreeType in DejaVu Sans (algorithm/text.h), anti-aliased, and blended over the
// image in linear premultiplied colour; the depth channel is passed through unchanged.
//
// With avoidData (on by default) and the camera inport connected, the bar and the triad keep
// off the data: where the box the collector framed (its inputs' bounds) would lie under the bar
// in its corner, the bar goes to the first other corner that leaves room (the one across, then
// the one above or below, then the opposite one), and the triad likewise, also keeping off
// the bar; where no corner does, they stay where they were asked to be.
class ColorLegend : public Processor {
public:
    enum class Corner { TopRight, TopLeft, BottomRight, BottomLeft };
    enum class Orientation { Vertical, Horizontal };
    enum class Sizing { Image, Pixels };
    // Sizing image: the sizes are for an image whose smaller side is this many pixels.
    static constexpr double kReferenceSide = 600.0;

    explicit ColorLegend(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override { return statistics_; }

    // The tick values the legend labels: `count` values evenly spaced over the range, ends
    // included; and the label of one (3 significant digits, no trailing zeros).
    static std::vector<double> tickValues(glm::dvec2 range, int count);
    static std::string tickLabel(double value, glm::dvec2 range);

private:
    TransferFunctionProperty colorMap_;
    StringProperty title_;
    StringProperty units_;
    IntProperty ticks_;
    EnumProperty<Corner> position_;
    EnumProperty<Orientation> orientation_;
    FloatProperty length_;
    IntProperty barWidth_;
    IntProperty fontSize_;
    EnumProperty<Sizing> sizing_;
    ColorProperty textColor_;
    BoolProperty triad_;
    EnumProperty<Corner> triadPosition_;
    BoolProperty avoidData_;
    ImageInport input_;
    FragmentListInport camera_;
    ImageOutport output_;
    Json statistics_ = Json::object();
};

}  // namespace strata
