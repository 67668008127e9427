#pragma once

#include <memory>
#include <string>
#include <vector>

namespace strata {

// A line of text rasterised by FreeType: 8-bit coverage, row 0 at the top. `baseline` is the
// row the glyphs stand on; `ascent` the pixels above it (the font's, so lines of one size
// align), `descent` those below.
struct TextBitmap {
    int width = 0;
    int height = 0;
    int baseline = 0;
    std::vector<float> coverage;  // width * height, in [0, 1]

    float at(int x, int y) const { return coverage[static_cast<std::size_t>(y) * width + x]; }
};

// Text in one font at one pixel size (UTF-8 in, kerning applied, grey-scale anti-aliasing).
// The font file: STRATA_FONT when set, else DejaVu Sans from Debian's fonts-dejavu-core
// (/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf, or the same name under the other usual font
// folders); a missing font is an Error that names where it looked and the package to install.
class TextRenderer {
public:
    explicit TextRenderer(int pixelSize, const std::string& fontFile = "");
    ~TextRenderer();
    TextRenderer(const TextRenderer&) = delete;
    TextRenderer& operator=(const TextRenderer&) = delete;

    TextBitmap render(const std::string& utf8) const;
    int lineHeight() const;
    const std::string& fontFile() const;

    // Where the default font is; throws Error when it is nowhere.
    static std::string defaultFontFile();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace strata
