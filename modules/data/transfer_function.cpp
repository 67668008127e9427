#include "transfer_function.h"

#include "core/error.h"
#include "core/strings.h"

namespace strata {

glm::dvec4 TransferFunction::sample(double value) const {
    if (points.empty())
        return glm::dvec4(0.0);
    if (value <= points.front().value)
        return points.front().color;
    if (value >= points.back().value)
        return points.back().color;
    for (std::size_t i = 1; i < points.size(); ++i) {
        const Point& a = points[i - 1];
        const Point& b = points[i];
        if (value <= b.value) {
            const double span = b.value - a.value;
            const double t = span > 0 ? (value - a.value) / span : 1.0;
            return glm::mix(a.color, b.color, t);
        }
    }
    return points.back().color;
}

std::vector<glm::vec4> TransferFunction::table(int size) const {
    std::vector<glm::vec4> out(static_cast<std::size_t>(size));
    for (int i = 0; i < size; ++i) {
        const double t = size > 1 ? static_cast<double>(i) / (size - 1) : 0.0;
        out[static_cast<std::size_t>(i)] = glm::vec4(sample(range.x + t * (range.y - range.x)));
    }
    return out;
}

void TransferFunction::validate(const std::string& who) const {
    if (points.empty())
        throw Error(who + ": transfer function has no points");
    if (!(range.x < range.y)) {
        throw Error(who + ": transfer function range [" + formatNumber(range.x) + ", " +
                    formatNumber(range.y) + "] is empty or inverted");
    }
    for (std::size_t i = 0; i < points.size(); ++i) {
        if (i > 0 && points[i].value < points[i - 1].value) {
            throw Error(who + ": transfer function points must ascend (point " + std::to_string(i) +
                        " at " + formatNumber(points[i].value) + " follows " +
                        formatNumber(points[i - 1].value) + ")");
        }
        for (int c = 0; c < 4; ++c) {
            if (!(points[i].color[c] >= 0.0 && points[i].color[c] <= 1.0)) {
                throw Error(who + ": transfer function point " + std::to_string(i) +
                            " has a colour component outside [0, 1]");
            }
        }
    }
}

}  // namespace strata
