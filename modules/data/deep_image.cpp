#include "deep_image.h"

namespace strata {

bool DeepImage::consistent() const {
    if (width < 0 || height < 0 || offsets.size() != pixelCount() + 1 || offsets.front() != 0 ||
        offsets.back() != samples.size())
        return false;
    for (std::size_t p = 0; p + 1 < offsets.size(); ++p) {
        if (offsets[p + 1] < offsets[p])
            return false;
    }
    return true;
}

glm::dvec4 flattenDeepPixel(std::span<const DeepSample> samples) {
    glm::dvec4 sum(0.0);
    for (const DeepSample& s : samples)
        sum += (1.0 - sum.a) * glm::dvec4(s.color);
    return sum;
}

}  // namespace strata
