#pragma once

#include <cmath>

namespace strata {

// The sRGB transfer function (IEC 61966-2-1), for 8-bit files whose values are display-encoded
// while Strata computes in linear light.
inline float srgbToLinear(float encoded) {
    return encoded <= 0.04045f ? encoded / 12.92f : std::pow((encoded + 0.055f) / 1.055f, 2.4f);
}

inline float linearToSrgb(float linear) {
    return linear <= 0.0031308f ? linear * 12.92f : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
}

}  // namespace strata
