#pragma once

#include <glm/glm.hpp>
#include <limits>
#include <memory>
#include <string_view>
#include <vector>

#include "gl/objects.h"

namespace strata {

// A rendered image: premultiplied RGBA colour in linear floats and, per pixel, the depth of the
// first surface that is opaque enough (distance along the view ray in world units; +infinity
// where the ray hits nothing). Row 0 is the top row.
//
// An image made on the GPU may also carry its texture; when nothing read the producer's outport
// on the CPU (OutportBase::isRead), it carries only the texture and `color` and `depth` are
// empty (hasPixels() false), so that a display draws it without a download.
struct Image {
    static constexpr std::string_view kDataTypeName = "Image";

    int width = 0;
    int height = 0;
    std::vector<glm::vec4> color;
    std::vector<float> depth;

    Image() = default;
    Image(int w, int h)
        : width(w),
          height(h),
          color(static_cast<std::size_t>(w) * h, glm::vec4(0.0f)),
          depth(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity()) {}

    // The colour on the GPU (RGBA32F, premultiplied, GL's row order: row 0 at the bottom), valid
    // until its producer runs again; null for images made on the CPU.
    std::shared_ptr<const gl::Texture2D> texture;

    bool hasPixels() const { return color.size() == static_cast<std::size_t>(width) * height; }
    glm::vec4& at(int x, int y) { return color[static_cast<std::size_t>(y) * width + x]; }
    const glm::vec4& at(int x, int y) const {
        return color[static_cast<std::size_t>(y) * width + x];
    }
};

}  // namespace strata
