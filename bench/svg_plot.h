#pragma once
// A small SVG line plot for benchmark results, so each benchmark writes its own figure for
// docs/ without a plotting toolchain. Linear or log10 axes, one polyline with markers per series.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace strata::bench {

struct Series {
    std::string name;
    std::vector<double> x, y;
};

struct PlotOptions {
    std::string title, xLabel, yLabel;
    bool logX = false, logY = false;
};

inline void writeSvgPlot(const std::string& path, const std::vector<Series>& series,
                         const PlotOptions& options) {
    const double width = 720, height = 440, left = 80, right = 180, top = 40, bottom = 60;
    auto tx = [&](double v) { return options.logX ? std::log10(v) : v; };
    auto ty = [&](double v) { return options.logY ? std::log10(v) : v; };
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (const auto& s : series) {
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            if ((options.logX && s.x[i] <= 0) || (options.logY && s.y[i] <= 0)) continue;
            x0 = std::min(x0, tx(s.x[i]));
            x1 = std::max(x1, tx(s.x[i]));
            y0 = std::min(y0, ty(s.y[i]));
            y1 = std::max(y1, ty(s.y[i]));
        }
    }
    if (!(x1 > x0)) x1 = x0 + 1;
    if (!(y1 > y0)) y1 = y0 + 1;
    if (!options.logY) y0 = std::min(y0, 0.0);
    const double plotW = width - left - right, plotH = height - top - bottom;
    auto px = [&](double v) { return left + (tx(v) - x0) / (x1 - x0) * plotW; };
    auto py = [&](double v) { return top + plotH - (ty(v) - y0) / (y1 - y0) * plotH; };
    const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b",
                            "#e377c2", "#7f7f7f"};
    std::ofstream out(path);
    out << "<svg xmlns='http://www.w3.org/2000/svg' width='" << width << "' height='" << height
        << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n";
    out << "<text x='" << left << "' y='24' font-size='14'>" << options.title << "</text>\n";
    out << "<rect x='" << left << "' y='" << top << "' width='" << plotW << "' height='" << plotH
        << "' fill='none' stroke='black'/>\n";
    for (int i = 0; i <= 4; ++i) {
        const double fx = x0 + (x1 - x0) * i / 4, fy = y0 + (y1 - y0) * i / 4;
        const double vx = options.logX ? std::pow(10, fx) : fx, vy = options.logY ? std::pow(10, fy) : fy;
        char bx[32], by[32];
        std::snprintf(bx, sizeof bx, "%.3g", vx);
        std::snprintf(by, sizeof by, "%.3g", vy);
        const double gx = left + plotW * i / 4, gy = top + plotH - plotH * i / 4;
        out << "<line x1='" << gx << "' y1='" << top << "' x2='" << gx << "' y2='" << top + plotH
            << "' stroke='#ddd'/><text x='" << gx << "' y='" << top + plotH + 16
            << "' text-anchor='middle'>" << bx << "</text>\n";
        out << "<line x1='" << left << "' y1='" << gy << "' x2='" << left + plotW << "' y2='" << gy
            << "' stroke='#ddd'/><text x='" << left - 6 << "' y='" << gy + 4
            << "' text-anchor='end'>" << by << "</text>\n";
    }
    out << "<text x='" << left + plotW / 2 << "' y='" << height - 16 << "' text-anchor='middle'>"
        << options.xLabel << (options.logX ? " (log)" : "") << "</text>\n";
    out << "<text transform='translate(18," << top + plotH / 2 << ") rotate(-90)' text-anchor='middle'>"
        << options.yLabel << (options.logY ? " (log)" : "") << "</text>\n";
    for (std::size_t k = 0; k < series.size(); ++k) {
        const auto& s = series[k];
        const char* c = colors[k % 8];
        out << "<polyline fill='none' stroke='" << c << "' stroke-width='2' points='";
        for (std::size_t i = 0; i < s.x.size(); ++i) out << px(s.x[i]) << "," << py(s.y[i]) << " ";
        out << "'/>\n";
        for (std::size_t i = 0; i < s.x.size(); ++i) {
            out << "<circle cx='" << px(s.x[i]) << "' cy='" << py(s.y[i]) << "' r='3' fill='" << c << "'/>\n";
        }
        const double ly = top + 16 + 18.0 * static_cast<double>(k);
        out << "<line x1='" << width - right + 12 << "' y1='" << ly << "' x2='" << width - right + 36
            << "' y2='" << ly << "' stroke='" << c << "' stroke-width='2'/><text x='"
            << width - right + 42 << "' y='" << ly + 4 << "'>" << s.name << "</text>\n";
    }
    out << "</svg>\n";
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace strata::bench
