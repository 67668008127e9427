#include "color_legend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "algorithm/text.h"
#include "data/camera_fit.h"
#include "data/color_maps.h"

namespace strata {
namespace {

// Blends `color` (linear RGB) with coverage `a` over pixel (x, y), premultiplied.
void blend(Image& image, int x, int y, glm::vec3 color, float a) {
    if (x < 0 || y < 0 || x >= image.width || y >= image.height || a <= 0.0f)
        return;
    glm::vec4& p = image.at(x, y);
    p = glm::vec4(color * a, a) + p * (1.0f - a);
}

void drawText(Image& image, const TextBitmap& text, int left, int top, glm::vec3 color) {
    for (int y = 0; y < text.height; ++y) {
        for (int x = 0; x < text.width; ++x)
            blend(image, left + x, top + y, color, text.at(x, y));
    }
}

// An anti-aliased line of width `width` from a to b (pixel coordinates): coverage from the
// distance to the segment, one pixel of ramp.
void drawLine(Image& image, glm::dvec2 a, glm::dvec2 b, double width, glm::vec3 color) {
    const glm::ivec2 lo = glm::ivec2(glm::floor(glm::min(a, b) - width));
    const glm::ivec2 hi = glm::ivec2(glm::ceil(glm::max(a, b) + width));
    const glm::dvec2 ab = b - a;
    const double len2 = std::max(glm::dot(ab, ab), 1e-12);
    for (int y = lo.y; y <= hi.y; ++y) {
        for (int x = lo.x; x <= hi.x; ++x) {
            const glm::dvec2 p(x + 0.5, y + 0.5);
            const double t = std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0);
            const double d = glm::length(p - (a + t * ab));
            const double cover = std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0);
            blend(image, x, y, color, static_cast<float>(cover));
        }
    }
}

void fillRect(Image& image, int x0, int y0, int x1, int y1, glm::vec3 color, float a) {
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x)
            blend(image, x, y, color, a);
    }
}

// Top-left corner of a box of size `box` placed in `corner` with `margin` pixels to the edges.
glm::ivec2 place(ColorLegend::Corner corner, glm::ivec2 box, glm::ivec2 image, int margin) {
    using Corner = ColorLegend::Corner;
    const bool right = corner == Corner::TopRight || corner == Corner::BottomRight;
    const bool bottom = corner == Corner::BottomRight || corner == Corner::BottomLeft;
    return {right ? image.x - margin - box.x : margin, bottom ? image.y - margin - box.y : margin};
}

const std::vector<EnumProperty<ColorLegend::Corner>::Choice> kCorners = {
    {ColorLegend::Corner::TopRight, "topRight"},
    {ColorLegend::Corner::TopLeft, "topLeft"},
    {ColorLegend::Corner::BottomRight, "bottomRight"},
    {ColorLegend::Corner::BottomLeft, "bottomLeft"}};

// What the bar and its ticks are drawn with.
struct BarStyle {
    const TransferFunction& map;
    glm::vec3 ink;
    int bar, length, tickLength, gap, lineHeight;
    const std::vector<double>& values;
    const std::vector<TextBitmap>& labels;
};

// The frame around a bar whose top-left corner is `at` and whose size is `extent`.
void drawBarFrame(Image& image, const BarStyle& s, glm::ivec2 at, glm::ivec2 extent) {
    drawLine(image, glm::dvec2(at), glm::dvec2(at.x + extent.x, at.y), 1.0, s.ink);
    drawLine(image, glm::dvec2(at.x, at.y + extent.y), glm::dvec2(at.x + extent.x, at.y + extent.y),
             1.0, s.ink);
    drawLine(image, glm::dvec2(at), glm::dvec2(at.x, at.y + extent.y), 1.0, s.ink);
    drawLine(image, glm::dvec2(at.x + extent.x, at.y), glm::dvec2(at.x + extent.x, at.y + extent.y),
             1.0, s.ink);
}

glm::vec3 mapColor(const TransferFunction& map, double t) {
    return glm::vec3(glm::dvec3(map.sample(map.range.x + t * (map.range.y - map.range.x))));
}

Json tickJson(const BarStyle& s, std::size_t i, double pixel) {
    return {{"value", s.values[i]},
            {"label", ColorLegend::tickLabel(s.values[i], s.map.range)},
            {"pixel", std::lround(pixel)}};
}

// A vertical bar with its top-left corner at `at` (the high end on top), ticks and labels to
// its right. Returns the ticks and the bar's [left, top, width, height].
std::pair<Json, Json> drawVerticalBar(Image& image, const BarStyle& s, glm::ivec2 at) {
    for (int row = 0; row < s.length; ++row) {
        // Row 0 at the top is the high end.
        const double t = s.length > 1 ? 1.0 - double(row) / (s.length - 1) : 0.0;
        fillRect(image, at.x, at.y + row, at.x + s.bar, at.y + row + 1, mapColor(s.map, t), 1.0f);
    }
    drawBarFrame(image, s, at, {s.bar, s.length});
    Json ticks = Json::array();
    for (std::size_t i = 0; i < s.values.size(); ++i) {
        const double t = s.values.size() > 1 ? double(i) / double(s.values.size() - 1) : 0.0;
        const double ty = at.y + (1.0 - t) * s.length;
        drawLine(image, {at.x + s.bar, ty}, {at.x + s.bar + s.tickLength, ty}, 1.0, s.ink);
        const TextBitmap& label = s.labels[i];
        // The label's digits centred on the tick: the baseline half the x-height below it.
        const int top = static_cast<int>(std::lround(ty)) - label.baseline + s.lineHeight / 3;
        drawText(image, label, at.x + s.bar + s.tickLength + s.gap, top, s.ink);
        ticks.push_back(tickJson(s, i, ty));
    }
    return {ticks, Json{at.x, at.y, s.bar, s.length}};
}

// A horizontal bar with its top-left corner at `at` (the low end on the left), ticks and
// labels below it.
std::pair<Json, Json> drawHorizontalBar(Image& image, const BarStyle& s, glm::ivec2 at) {
    for (int col = 0; col < s.length; ++col) {
        const double t = s.length > 1 ? double(col) / (s.length - 1) : 0.0;
        fillRect(image, at.x + col, at.y, at.x + col + 1, at.y + s.bar, mapColor(s.map, t), 1.0f);
    }
    drawBarFrame(image, s, at, {s.length, s.bar});
    Json ticks = Json::array();
    for (std::size_t i = 0; i < s.values.size(); ++i) {
        const double t = s.values.size() > 1 ? double(i) / double(s.values.size() - 1) : 0.0;
        const double tx = at.x + t * s.length;
        drawLine(image, {tx, at.y + s.bar}, {tx, at.y + s.bar + s.tickLength}, 1.0, s.ink);
        const TextBitmap& label = s.labels[i];
        drawText(image, label, static_cast<int>(std::lround(tx)) - label.width / 2,
                 at.y + s.bar + s.tickLength + s.gap, s.ink);
        ticks.push_back(tickJson(s, i, tx));
    }
    return {ticks, Json{at.x, at.y, s.length, s.bar}};
}

// The side of the triad's square: 4 em, at least 40 pixels times the legend's scale.
int triadExtent(double scale, int fontSize) {
    return std::max(static_cast<int>(std::lround(40 * scale)), 4 * fontSize);
}

// The corner a box of `box` pixels goes in: `wanted`, or the first of its alternatives (the
// corner across, the one above or below, the opposite one) where it meets neither the data's
// outline nor the boxes already placed; `wanted` when every corner meets one.
ColorLegend::Corner keepOff(ColorLegend::Corner wanted, glm::ivec2 box, glm::ivec2 image,
                            int margin, const std::vector<glm::dvec2>& outline,
                            const std::vector<std::pair<glm::ivec2, glm::ivec2>>& placed) {
    using Corner = ColorLegend::Corner;
    const bool right = wanted == Corner::TopRight || wanted == Corner::BottomRight;
    const bool bottom = wanted == Corner::BottomRight || wanted == Corner::BottomLeft;
    const auto corner = [](bool r, bool b) {
        return b ? (r ? Corner::BottomRight : Corner::BottomLeft)
                 : (r ? Corner::TopRight : Corner::TopLeft);
    };
    for (const Corner c :
         {wanted, corner(!right, bottom), corner(right, !bottom), corner(!right, !bottom)}) {
        const glm::ivec2 at = place(c, box, image, margin);
        // A margin's width of room around the box, so that it does not touch the data either.
        const glm::dvec2 lo = glm::dvec2(at) - double(margin) / 2.0;
        const glm::dvec2 hi = glm::dvec2(at + box) + double(margin) / 2.0;
        bool free = !rectangleMeetsOutline(lo, hi, outline);
        for (const auto& [otherAt, otherBox] : placed) {
            free = free && (at.x + box.x <= otherAt.x || otherAt.x + otherBox.x <= at.x ||
                            at.y + box.y <= otherAt.y || otherAt.y + otherBox.y <= at.y);
        }
        if (free)
            return c;
    }
    return wanted;
}

std::string cornerName(ColorLegend::Corner corner) {
    return EnumProperty<ColorLegend::Corner>::nameOf(kCorners, corner);
}

// The world axes as `camera` sees them, in a square of 4 em (at least 40 pixels times the
// legend's scale) in `corner`.
// Returns its geometry in pixel coordinates (x right, y down), the axes in the order drawn
// (back to front).
Json drawTriad(Image& image, const Camera& camera, const TextRenderer& font, int fontSize,
               double scale, ColorLegend::Corner corner, int margin) {
    const glm::dmat3 view(camera.viewMatrix());
    const int size = triadExtent(scale, fontSize);
    const glm::ivec2 at = place(corner, {size, size}, {image.width, image.height}, margin);
    const glm::dvec2 centre = glm::dvec2(at) + glm::dvec2(size * 0.5);
    const double arm = size * 0.5 - fontSize;
    const glm::vec3 colors[3] = {{0.9f, 0.15f, 0.1f}, {0.2f, 0.8f, 0.2f}, {0.25f, 0.4f, 1.0f}};
    const char* names[3] = {"x", "y", "z"};
    // Axes drawn back to front, so the one pointing at the viewer is on top.
    int order[3] = {0, 1, 2};
    std::sort(order, order + 3, [&](int a, int b) { return view[a].z < view[b].z; });
    const double lineWidth = std::max(1.0, 2.0 * scale);
    Json axes = Json::array();
    for (const int axis : order) {
        const glm::dvec3 d = view * glm::dvec3(axis == 0, axis == 1, axis == 2);
        const glm::dvec2 tip = centre + arm * glm::dvec2(d.x, -d.y);
        drawLine(image, centre, tip, lineWidth, colors[axis]);
        const TextBitmap label = font.render(names[axis]);
        const glm::dvec2 at2 = centre + (arm + 0.6 * fontSize) * glm::dvec2(d.x, -d.y);
        const glm::ivec2 labelAt(static_cast<int>(at2.x) - label.width / 2,
                                 static_cast<int>(at2.y) - label.height / 2);
        drawText(image, label, labelAt.x, labelAt.y, colors[axis]);
        axes.push_back({{"axis", names[axis]},
                        {"tip", {tip.x, tip.y}},
                        {"towardsViewer", d.z},
                        {"label", {labelAt.x, labelAt.y, label.width, label.height}}});
    }
    return {
        {"centre", {centre.x, centre.y}}, {"arm", arm}, {"lineWidth", lineWidth}, {"axes", axes}};
}

}  // namespace

const ProcessorInfo& ColorLegend::processorInfo() {
    static const ProcessorInfo info{
        "ColorLegend", "Colour Legend", "Annotation",
        "Draws a colour bar of a colour map with its title, units and tick labels (FreeType, "
        "DejaVu Sans) in a corner of the image, and optionally an orientation triad of the "
        "camera's view of the world axes."};
    return info;
}

ColorLegend::ColorLegend(std::string identifier)
    : Processor(std::move(identifier)),
      colorMap_("colorMap", "Colour map", colorMapTransferFunction("viridis", {0.0, 1.0}, {}),
                "The colour map the bar shows, over its range (link it to the transfer function "
                "or scalar map it explains); opacity is not shown"),
      title_("title", "Title", "", "Text above the bar"),
      units_("units", "Units", "", "Written after the title in brackets: 'Speed (cm/s)'"),
      ticks_("ticks", "Ticks", 5, 2, 21,
             "Tick labels at this many evenly spaced values, both ends of the range included"),
      position_("position", "Position", kCorners, Corner::TopRight,
                "The image corner the bar sits in"),
      orientation_("orientation", "Orientation",
                   {{Orientation::Vertical, "vertical"}, {Orientation::Horizontal, "horizontal"}},
                   Orientation::Vertical,
                   "vertical: low values at the bottom; horizontal: low values at the left"),
      length_("length", "Length", 0.4, 0.05, 1.0,
              "Bar length as a fraction of the image height "
              "(vertical) or width (horizontal)"),
      barWidth_("barWidth", "Bar width", 14, 2, 200, "Pixels across the bar"),
      fontSize_("fontSize", "Font size", 14, 6, 200, "Pixels per em of the text"),
      sizing_("sizing", "Sizing", {{Sizing::Image, "image"}, {Sizing::Pixels, "pixels"}},
              Sizing::Image,
              "image: barWidth and fontSize (and so the margins and the triad) are pixels of an "
              "image whose smaller side is 600, and scale with the image (text at least 6 "
              "pixels); pixels: they are pixels whatever the image size"),
      textColor_("textColor", "Text colour", {1.0, 1.0, 1.0}, "Text, ticks and frame (linear RGB)"),
      triad_("triad", "Orientation triad", false,
             "Draw the world x (red), y (green) and z (blue) axes as the camera sees them "
             "(needs the camera inport)"),
      triadPosition_("triadPosition", "Triad position", kCorners, Corner::BottomLeft,
                     "The image corner the triad sits in"),
      avoidData_("avoidData", "Keep off the data", true,
                 "Move the bar and the triad to another corner where they would cover the box "
                 "the collector framed and another corner leaves room (needs the camera "
                 "inport)"),
      input_("input", "The image to annotate"),
      camera_("camera", "A fragment list whose camera the triad shows", true),
      output_("image", "The image with the legend") {
    addProperty(colorMap_);
    addProperty(title_);
    addProperty(units_);
    addProperty(ticks_);
    addProperty(position_);
    addProperty(orientation_);
    addProperty(length_);
    addProperty(barWidth_);
    addProperty(fontSize_);
    addProperty(sizing_);
    addProperty(textColor_);
    addProperty(triad_);
    addProperty(triadPosition_);
    addProperty(avoidData_);
    addPort(input_);
    addPort(camera_);
    addPort(output_);
}

std::vector<double> ColorLegend::tickValues(glm::dvec2 range, int count) {
    std::vector<double> v;
    for (int i = 0; i < count; ++i) {
        const double t = count > 1 ? double(i) / (count - 1) : 0.0;
        double value = range.x + t * (range.y - range.x);
        // A value that is zero up to rounding prints as 0, not 1e-17.
        if (std::abs(value) < 1e-12 * std::max(std::abs(range.x), std::abs(range.y)))
            value = 0.0;
        v.push_back(value);
    }
    return v;
}

std::string ColorLegend::tickLabel(double value, glm::dvec2 /*range*/) {
    char text[64];
    std::snprintf(text, sizeof text, "%.3g", value);
    std::string s = text;
    // U+2212 MINUS SIGN, as typeset, instead of the hyphen.
    if (!s.empty() && s[0] == '-')
        s = "\u2212" + s.substr(1);
    return s;
}

void ColorLegend::process() {
    const auto in = input_.getData();
    if (!in->hasPixels()) {
        throw Error("ColorLegend: the input image has no pixels on the CPU");
    }
    auto out = std::make_shared<Image>(*in);
    out->texture.reset();
    Image& image = *out;
    const glm::vec3 ink(textColor_.get());
    // With sizing image, the sizes scale with the image's smaller side (1 at 600 pixels).
    const double scale = sizing_.value() == Sizing::Pixels
                             ? 1.0
                             : std::min(image.width, image.height) / kReferenceSide;
    const int fontSize = std::max(6, static_cast<int>(std::lround(fontSize_.get() * scale)));
    const TextRenderer font(fontSize);
    const TransferFunction& map = colorMap_.get();
    const bool vertical = orientation_.value() == Orientation::Vertical;
    const int margin = std::max(static_cast<int>(std::lround(8 * scale)), fontSize / 2 + 4);
    const int bar = std::max(2, static_cast<int>(std::lround(barWidth_.get() * scale)));
    const int length = std::max(
        8, static_cast<int>(std::lround(length_.get() * (vertical ? image.height : image.width))));

    std::string heading = title_.get();
    if (!units_.get().empty())
        heading += (heading.empty() ? "(" : " (") + units_.get() + ")";
    const TextBitmap headingText = font.render(heading);
    const std::vector<double> values = tickValues(map.range, ticks_.get());
    std::vector<TextBitmap> labels;
    int labelWidth = 0;
    for (const double v : values) {
        labels.push_back(font.render(tickLabel(v, map.range)));
        labelWidth = std::max(labelWidth, labels.back().width);
    }
    const int lineHeight = font.lineHeight();
    const int tickLength = std::max(3, bar / 3);
    const int gap = 3;
    // The box: heading on top; then the bar with ticks and labels to its right (vertical) or
    // below it (horizontal). Half a label's height above and below a vertical bar keeps the end
    // labels inside.
    glm::ivec2 box;
    if (vertical) {
        box = {std::max(headingText.width, bar + tickLength + gap + labelWidth),
               (heading.empty() ? 0 : lineHeight + gap) + length + lineHeight};
    } else {
        box = {std::max(headingText.width, length + labelWidth),
               (heading.empty() ? 0 : lineHeight + gap) + bar + tickLength + lineHeight};
    }
    const glm::ivec2 size(image.width, image.height);
    const auto list = camera_.getData();
    const std::vector<glm::dvec2> outline =
        avoidData_.get() && list ? screenOutline(list->camera, list->dataBounds, size)
                                 : std::vector<glm::dvec2>{};
    const Corner barCorner = keepOff(position_.value(), box, size, margin, outline, {});
    const glm::ivec2 at = place(barCorner, box, size, margin);
    int y = at.y;
    if (!heading.empty()) {
        drawText(image, headingText, at.x, y, ink);
        y += lineHeight + gap;
    }
    const BarStyle style{map, ink, bar, length, tickLength, gap, lineHeight, values, labels};
    const auto [ticksJson, barJson] =
        vertical ? drawVerticalBar(image, style, {at.x, y + lineHeight / 2})
                 : drawHorizontalBar(image, style, {at.x + labels.front().width / 2, y});
    statistics_ = Json::object();
    statistics_["ticks"] = ticksJson;
    statistics_["box"] = {at.x, at.y, box.x, box.y};
    statistics_["position"] = cornerName(barCorner);
    statistics_["bar"] = barJson;  // left, top, width, height in pixels
    statistics_["font"] = font.fontFile();
    statistics_["fontSize"] = fontSize;
    statistics_["scale"] = scale;

    if (triad_.get()) {
        if (!list) {
            throw Error(
                "ColorLegend: triad is on but the camera inport is not connected "
                "(connect the collector's fragments)");
        }
        const int triadSize = triadExtent(scale, fontSize);
        const Corner triadCorner = keepOff(triadPosition_.value(), {triadSize, triadSize}, size,
                                           margin, outline, {{at, box}});
        statistics_["triad"] =
            drawTriad(image, list->camera, font, fontSize, scale, triadCorner, margin);
        statistics_["triad"]["position"] = cornerName(triadCorner);
    }
    output_.setData(std::move(out));
}

}  // namespace strata
