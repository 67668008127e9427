#pragma once
// Line plots of benchmark results, so each benchmark writes its own figures for docs/ without a
// plotting toolchain. Linear or log10 axes, one polyline with markers per series. One layout, two
// back ends: SVG (text) and PNG (drawn with OpenImageIO, written through writeImage).
//
//   writePlot("docs/x.svg", series, options);   // or "docs/x.png"; writePlots("docs/x", ...) both

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/json_format.h"
#include "core/output_file.h"
#include "io/image_io.h"
#include "io/srgb.h"

namespace strata::bench {

struct Series {
    std::string name;
    std::vector<double> x, y;
};

struct PlotOptions {
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;
};

namespace detail {

struct Rgb {
    float r, g, b;
};

inline Rgb seriesColor(std::size_t k) {
    static const Rgb colors[] = {
        {0.84f, 0.15f, 0.16f}, {0.12f, 0.47f, 0.71f}, {0.17f, 0.63f, 0.17f}, {1.00f, 0.50f, 0.05f},
        {0.58f, 0.40f, 0.74f}, {0.55f, 0.34f, 0.29f}, {0.89f, 0.47f, 0.76f}, {0.50f, 0.50f, 0.50f}};
    return colors[k % 8];
}

inline std::string hex(Rgb c) {
    char s[8];
    std::snprintf(s, sizeof s, "#%02x%02x%02x", int(c.r * 255 + 0.5f), int(c.g * 255 + 0.5f),
                  int(c.b * 255 + 0.5f));
    return s;
}

// Drawing primitives both back ends provide; coordinates in pixels, y down.
class Canvas {
public:
    enum class Align { Left, Center, Right };
    virtual ~Canvas() = default;
    virtual void line(double x0, double y0, double x1, double y1, Rgb c, double width) = 0;
    virtual void rect(double x, double y, double w, double h, Rgb c) = 0;  // outline
    virtual void dot(double x, double y, Rgb c) = 0;
    virtual void text(double x, double y, const std::string& s, Align align, double size,
                      bool vertical = false) = 0;
};

class SvgCanvas : public Canvas {
public:
    SvgCanvas(double w, double h) {
        out_ << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='" << h
             << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' "
                "fill='white'/>\n";
    }
    void line(double x0, double y0, double x1, double y1, Rgb c, double width) override {
        out_ << "<line x1='" << x0 << "' y1='" << y0 << "' x2='" << x1 << "' y2='" << y1
             << "' stroke='" << hex(c) << "' stroke-width='" << width << "'/>\n";
    }
    void rect(double x, double y, double w, double h, Rgb c) override {
        out_ << "<rect x='" << x << "' y='" << y << "' width='" << w << "' height='" << h
             << "' fill='none' stroke='" << hex(c) << "'/>\n";
    }
    void dot(double x, double y, Rgb c) override {
        out_ << "<circle cx='" << x << "' cy='" << y << "' r='3' fill='" << hex(c) << "'/>\n";
    }
    void text(double x, double y, const std::string& s, Align align, double size,
              bool vertical) override {
        const char* anchor = align == Align::Left     ? "start"
                             : align == Align::Center ? "middle"
                                                      : "end";
        out_ << "<text font-size='" << size << "' text-anchor='" << anchor << "' ";
        if (vertical) {
            out_ << "transform='translate(" << x << "," << y << ") rotate(-90)'>";
        } else {
            out_ << "x='" << x << "' y='" << y << "'>";
        }
        for (char ch : s) {
            if (ch == '<')
                out_ << "&lt;";
            else if (ch == '&')
                out_ << "&amp;";
            else
                out_ << ch;
        }
        out_ << "</text>\n";
    }
    void save(const std::string& path) {
        out_ << "</svg>\n";
        writeOutputFile(path, out_.str());
    }

private:
    std::ostringstream out_;
};

// Draws sRGB values into an OpenImageIO buffer with DejaVu Sans (Debian's fonts-dejavu-core).
class PngCanvas : public Canvas {
public:
    PngCanvas(int w, int h) : buf_(OIIO::ImageSpec(w, h, 3, OIIO::TypeDesc::FLOAT)) {
        const float white[] = {1, 1, 1};
        OIIO::ImageBufAlgo::fill(buf_, white);
    }
    void line(double x0, double y0, double x1, double y1, Rgb c, double width) override {
        const float col[] = {c.r, c.g, c.b};
        const int n = std::max(1, int(std::lround(width)));
        // Thicken across the line's minor axis.
        const bool steep = std::abs(y1 - y0) > std::abs(x1 - x0);
        for (int k = 0; k < n; ++k) {
            const double o = k - (n - 1) / 2.0;
            OIIO::ImageBufAlgo::render_line(buf_, int(std::lround(x0 + (steep ? o : 0))),
                                            int(std::lround(y0 + (steep ? 0 : o))),
                                            int(std::lround(x1 + (steep ? o : 0))),
                                            int(std::lround(y1 + (steep ? 0 : o))), col);
        }
    }
    void rect(double x, double y, double w, double h, Rgb c) override {
        const float col[] = {c.r, c.g, c.b};
        OIIO::ImageBufAlgo::render_box(buf_, int(std::lround(x)), int(std::lround(y)),
                                       int(std::lround(x + w)), int(std::lround(y + h)), col,
                                       false);
    }
    void dot(double x, double y, Rgb c) override {
        const float col[] = {c.r, c.g, c.b};
        const int cx = int(std::lround(x)), cy = int(std::lround(y));
        OIIO::ImageBufAlgo::render_box(buf_, cx - 2, cy - 2, cx + 2, cy + 2, col, true);
    }
    void text(double x, double y, const std::string& s, Align align, double size,
              bool vertical) override {
        if (vertical) {
            // OpenImageIO draws horizontal text only: the y label goes above the axis instead.
            return;
        }
        const float black[] = {0, 0, 0};
        const auto ax = align == Align::Left     ? OIIO::ImageBufAlgo::TextAlignX::Left
                        : align == Align::Center ? OIIO::ImageBufAlgo::TextAlignX::Center
                                                 : OIIO::ImageBufAlgo::TextAlignX::Right;
        OIIO::ImageBufAlgo::render_text(buf_, int(std::lround(x)), int(std::lround(y)), s,
                                        int(std::lround(size * 1.15)), "DejaVuSans", black, ax);
    }
    void save(const std::string& path) {
        const int w = buf_.spec().width, h = buf_.spec().height;
        Image image(w, h);
        std::vector<float> pixels(std::size_t(w) * h * 3);
        buf_.get_pixels(OIIO::ROI(0, w, 0, h, 0, 1, 0, 3), OIIO::TypeDesc::FLOAT, pixels.data());
        for (std::size_t i = 0; i < image.color.size(); ++i) {
            image.color[i] = {srgbToLinear(pixels[3 * i]), srgbToLinear(pixels[3 * i + 1]),
                              srgbToLinear(pixels[3 * i + 2]), 1.0f};
        }
        writeImage(image, path, ImageFormat::Png, "plot");
    }

private:
    OIIO::ImageBuf buf_;
};

inline void drawPlot(Canvas& canvas, bool verticalLabels, const std::vector<Series>& series,
                     const PlotOptions& options, double width, double height) {
    const double left = 80, right = 200, top = 44, bottom = 60;
    auto tx = [&](double v) { return options.logX ? std::log10(v) : v; };
    auto ty = [&](double v) { return options.logY ? std::log10(v) : v; };
    auto usable = [&](const Series& s, std::size_t i) {
        return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && !(options.logX && s.x[i] <= 0) &&
               !(options.logY && s.y[i] <= 0);
    };
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& s : series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!usable(s, i))
                continue;
            x0 = std::min(x0, tx(s.x[i]));
            x1 = std::max(x1, tx(s.x[i]));
            y0 = std::min(y0, ty(s.y[i]));
            y1 = std::max(y1, ty(s.y[i]));
        }
    }
    if (!std::isfinite(x0))
        x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    if (!options.logY)
        y0 = std::min(y0, 0.0);
    if (!(x1 > x0))
        x1 = x0 + 1;
    if (!(y1 > y0))
        y1 = y0 + 1;
    const double plotW = width - left - right, plotH = height - top - bottom;
    auto px = [&](double v) { return left + (tx(v) - x0) / (x1 - x0) * plotW; };
    auto py = [&](double v) { return top + plotH - (ty(v) - y0) / (y1 - y0) * plotH; };
    const Rgb grid{0.87f, 0.87f, 0.87f}, black{0, 0, 0};
    using Align = Canvas::Align;
    canvas.text(left, 22, options.title, Align::Left, 14);
    for (int i = 0; i <= 4; ++i) {
        const double fx = x0 + (x1 - x0) * i / 4, fy = y0 + (y1 - y0) * i / 4;
        const double vx = options.logX ? std::pow(10, fx) : fx,
                     vy = options.logY ? std::pow(10, fy) : fy;
        char bx[32], by[32];
        std::snprintf(bx, sizeof bx, "%.3g", vx);
        std::snprintf(by, sizeof by, "%.3g", vy);
        const double gx = left + plotW * i / 4, gy = top + plotH - plotH * i / 4;
        canvas.line(gx, top, gx, top + plotH, grid, 1);
        canvas.text(gx, top + plotH + 16, bx, Align::Center, 12);
        canvas.line(left, gy, left + plotW, gy, grid, 1);
        canvas.text(left - 6, gy + 4, by, Align::Right, 12);
    }
    canvas.rect(left, top, plotW, plotH, black);
    canvas.text(left + plotW / 2, height - 16, options.xLabel + (options.logX ? " (log)" : ""),
                Align::Center, 12);
    const std::string yLabel = options.yLabel + (options.logY ? " (log)" : "");
    if (verticalLabels) {
        canvas.text(18, top + plotH / 2, yLabel, Align::Center, 12, true);
    } else {
        canvas.text(8, top - 8, yLabel, Align::Left, 12);
    }
    for (std::size_t k = 0; k < series.size(); ++k) {
        const auto& s = series[k];
        const Rgb c = seriesColor(k);
        bool have = false;
        double lx = 0, ly = 0;
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (!usable(s, i))
                continue;
            const double x = px(s.x[i]), y = py(s.y[i]);
            if (have)
                canvas.line(lx, ly, x, y, c, 2);
            lx = x, ly = y, have = true;
        }
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if (usable(s, i))
                canvas.dot(px(s.x[i]), py(s.y[i]), c);
        }
        const double legendY = top + 16 + 18.0 * static_cast<double>(k);
        canvas.line(width - right + 12, legendY, width - right + 36, legendY, c, 2);
        canvas.text(width - right + 42, legendY + 4, s.name, Align::Left, 12);
    }
}

}  // namespace detail

// Writes an SVG or a PNG, chosen by the path's extension (".svg" or ".png").
inline void writePlot(const std::string& path, const std::vector<Series>& series,
                      const PlotOptions& options) {
    const double width = 740, height = 440;
    const bool png = path.size() > 4 && path.compare(path.size() - 4, 4, ".png") == 0;
    if (png) {
        detail::PngCanvas canvas{static_cast<int>(width), static_cast<int>(height)};
        detail::drawPlot(canvas, false, series, options, width, height);
        canvas.save(path);
    } else {
        detail::SvgCanvas canvas(width, height);
        detail::drawPlot(canvas, true, series, options, width, height);
        canvas.save(path);
    }
}

// Writes `base`.svg and `base`.png.
inline void writePlots(const std::string& base, const std::vector<Series>& series,
                       const PlotOptions& options) {
    writePlot(base + ".svg", series, options);
    writePlot(base + ".png", series, options);
}

// The sum of a processor's per-pass GPU times (its statistics()["gpuMilliseconds"]); 0 when it
// timed nothing.
inline double totalGpuMilliseconds(const Json& statistics) {
    double ms = 0;
    const auto passes = statistics.find("gpuMilliseconds");
    if (passes == statistics.end())
        return 0;
    for (const auto& [pass, value] : passes->items())
        ms += value.get<double>();
    return ms;
}

inline double median(std::vector<double> v) {
    if (v.empty())
        return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace strata::bench
