#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

namespace strata {

// A 1D piecewise-linear map from data values to premultiplication-free RGBA. Points are given
// at data values (ascending); below the first and above the last point the end colours hold.
// `range` is the value interval a lookup table covers (the GPU samples it there).
struct TransferFunction {
    struct Point {
        double value;
        glm::dvec4 color;  // RGBA in [0, 1]
        bool operator==(const Point&) const = default;
    };

    glm::dvec2 range{0.0, 1.0};
    std::vector<Point> points;
    // Set when the points come from a named colour map (data/color_maps.h): its name and the
    // (value, opacity) points its opacity was given by; the JSON form is then
    // {"preset": name, "range": [lo, hi], "alpha": ...} and the points follow from it.
    std::string preset;
    std::vector<glm::dvec2> alpha;

    bool operator==(const TransferFunction&) const = default;

    glm::dvec4 sample(double value) const;
    // `size` evenly spaced samples over `range` (RGBA each), for a 1D texture.
    std::vector<glm::vec4> table(int size) const;
    // Throws Error "<who>: ..." for no points, an inverted or empty range, unsorted points,
    // or components outside [0, 1].
    void validate(const std::string& who) const;
};

}  // namespace strata
