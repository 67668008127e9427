#include "reference_compositor.h"

#include <algorithm>
#include <cmath>

namespace strata {

std::uint32_t packUnorm4x8(const glm::dvec4& color) {
    std::uint32_t packed = 0;
    for (int c = 0; c < 4; ++c) {
        // GLSL: round(clamp(c, 0, 1) * 255.0). Half steps may round either way there (Mesa
        // rounds to even, as nearbyint does here); tests keep their data off half steps.
        const auto byte =
            static_cast<std::uint32_t>(std::nearbyint(std::clamp(color[c], 0.0, 1.0) * 255.0));
        packed |= byte << (8 * c);
    }
    return packed;
}

glm::dvec4 quantizeUnorm8(const glm::dvec4& color) {
    const std::uint32_t packed = packUnorm4x8(color);
    glm::dvec4 out;
    for (int c = 0; c < 4; ++c)
        out[c] = static_cast<double>((packed >> (8 * c)) & 0xFFu) / 255.0;
    return out;
}

static glm::dvec4 composite(std::vector<ReferenceFragment> fragments, const glm::dvec4& opaqueColor,
                            double opaqueDepth, const glm::dvec4& background) {
    std::stable_sort(fragments.begin(), fragments.end(),
                     [](const ReferenceFragment& a, const ReferenceFragment& b) {
                         if (a.depth != b.depth)
                             return a.depth < b.depth;
                         return packUnorm4x8(glm::dvec4(a.color, a.alpha)) <
                                packUnorm4x8(glm::dvec4(b.color, b.alpha));
                     });
    glm::dvec4 sum(0.0);
    for (const auto& f : fragments) {
        if (f.depth >= opaqueDepth)
            break;
        const double weight = (1.0 - sum.a) * f.alpha;
        sum += glm::dvec4(f.color * weight, weight);
    }
    sum += (1.0 - sum.a) * opaqueColor;
    sum += (1.0 - sum.a) * background;
    return sum;
}

glm::dvec4 compositeReference(std::vector<ReferenceFragment> fragments,
                              const glm::dvec4& opaqueColor, double opaqueDepth,
                              const glm::dvec4& background) {
    return composite(std::move(fragments), opaqueColor, opaqueDepth, background);
}

glm::dvec4 compositeReferenceQuantized(std::vector<ReferenceFragment> fragments,
                                       const glm::dvec4& opaqueColor, double opaqueDepth,
                                       const glm::dvec4& background) {
    for (auto& f : fragments) {
        const glm::dvec4 q = quantizeUnorm8(glm::dvec4(f.color, f.alpha));
        f.color = glm::dvec3(q);
        f.alpha = q.a;
    }
    return composite(std::move(fragments), opaqueColor, opaqueDepth, background);
}

}  // namespace strata

namespace strata {
glm::dvec4 compositeReferenceNearest(std::vector<ReferenceFragment> fragments, std::size_t limit,
                                     const glm::dvec4& opaqueColor, double opaqueDepth,
                                     const glm::dvec4& background, bool quantize) {
    if (quantize) {
        for (auto& f : fragments) {
            const glm::dvec4 q = quantizeUnorm8(glm::dvec4(f.color, f.alpha));
            f.color = glm::dvec3(q);
            f.alpha = q.a;
        }
    }
    std::erase_if(fragments, [&](const ReferenceFragment& f) { return f.depth >= opaqueDepth; });
    std::stable_sort(fragments.begin(), fragments.end(),
                     [](const ReferenceFragment& a, const ReferenceFragment& b) {
                         if (a.depth != b.depth)
                             return a.depth < b.depth;
                         return packUnorm4x8(glm::dvec4(a.color, a.alpha)) <
                                packUnorm4x8(glm::dvec4(b.color, b.alpha));
                     });
    if (fragments.size() > limit) {
        double transmittance = 1.0, alphaSum = 0.0;
        glm::dvec3 colorSum(0.0);
        for (std::size_t i = limit; i < fragments.size(); ++i) {
            transmittance *= 1.0 - fragments[i].alpha;
            alphaSum += fragments[i].alpha;
            colorSum += fragments[i].alpha * fragments[i].color;
        }
        const double tailDepth = fragments[limit - 1].depth;
        fragments.resize(limit);
        if (alphaSum > 0)
            fragments.push_back({tailDepth, colorSum / alphaSum, 1.0 - transmittance});
    }
    // Already ordered; composite() re-sorts stably, and the tail sits at the last kept depth
    // with its own colour, so give it a depth just behind to keep it last.
    if (!fragments.empty() && fragments.size() > limit) {
        fragments.back().depth = std::nextafter(fragments.back().depth, INFINITY);
    }
    return composite(std::move(fragments), opaqueColor, opaqueDepth, background);
}
}  // namespace strata
