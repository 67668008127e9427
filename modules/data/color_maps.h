#pragma once

#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "transfer_function.h"

namespace strata {

// Named colour maps, in linear RGB (converted from their published sRGB tables), each 33
// samples evenly spaced over [0, 1]:
//   viridis, magma   matplotlib's perceptually uniform sequential maps (van der Walt & Smith)
//   coolWarm         Moreland's diverging blue-white-red map (matplotlib's coolwarm)
//   grey             black to white, even steps in sRGB
//   electrostatics   red (negative) - white (neutral) - blue (positive), the convention of
//                    APBS, PyMOL and ChimeraX; even steps in sRGB
// A transfer function names one with {"preset": name, "range": [lo, hi]}: the map's 0 lies at
// lo, its 1 at hi (a diverging map's white at the middle of the range).
const std::vector<std::string>& colorMapNames();
bool isColorMap(const std::string& name);
// The map at t in [0, 1] (clamped), linear RGB; throws Error for an unknown name.
glm::dvec3 sampleColorMap(const std::string& name, double t);
// The transfer function of a named map over `range`, with opacity from `alpha` (value, opacity
// points, piecewise linear, end values held; opaque when empty). Its points are the map's 33
// samples and the alpha points, so both are exact at their own points.
TransferFunction colorMapTransferFunction(const std::string& name, glm::dvec2 range,
                                          const std::vector<glm::dvec2>& alpha);

}  // namespace strata
