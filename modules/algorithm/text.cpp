#include "text.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/error.h"

namespace strata {
namespace {

// Code points of a UTF-8 string; a malformed byte becomes U+FFFD.
std::vector<char32_t> decodeUtf8(const std::string& s) {
    std::vector<char32_t> out;
    for (std::size_t i = 0; i < s.size();) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const int extra = c < 0x80           ? 0
                          : (c >> 5) == 0x6  ? 1
                          : (c >> 4) == 0xE  ? 2
                          : (c >> 3) == 0x1E ? 3
                                             : -1;
        if (extra < 0 || i + extra >= s.size()) {
            out.push_back(0xFFFD);
            ++i;
            continue;
        }
        char32_t cp = extra == 0 ? c : c & (0x3F >> extra);
        bool ok = true;
        for (int k = 1; k <= extra; ++k) {
            const unsigned char d = static_cast<unsigned char>(s[i + k]);
            ok = ok && (d >> 6) == 0x2;
            cp = (cp << 6) | (d & 0x3F);
        }
        out.push_back(ok ? cp : 0xFFFD);
        i += ok ? extra + 1 : 1;
    }
    return out;
}

}  // namespace

struct TextRenderer::Impl {
    FT_Library library = nullptr;
    FT_Face face = nullptr;
    std::string file;
    int ascent = 0, descent = 0, lineHeight = 0;
};

std::string TextRenderer::defaultFontFile() {
    if (const char* env = std::getenv("STRATA_FONT"); env && *env) {
        if (!std::filesystem::is_regular_file(env))
            throw Error("text: STRATA_FONT '" + std::string(env) + "' is not a font file");
        return env;
    }
    const char* folders[] = {"/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu",
                             "/usr/share/fonts/TTF", "/usr/local/share/fonts",
                             "/usr/share/fonts/truetype"};
    std::string looked;
    for (const char* folder : folders) {
        const std::filesystem::path p = std::filesystem::path(folder) / "DejaVuSans.ttf";
        if (std::filesystem::is_regular_file(p))
            return p.string();
        looked += std::string(looked.empty() ? "" : ", ") + folder;
    }
    throw Error("text: font DejaVuSans.ttf not found (looked in " + looked +
                "); install Debian's fonts-dejavu-core or set STRATA_FONT to a .ttf file");
}

TextRenderer::TextRenderer(int pixelSize, const std::string& fontFile)
    : impl_(std::make_unique<Impl>()) {
    impl_->file = fontFile.empty() ? defaultFontFile() : fontFile;
    if (FT_Init_FreeType(&impl_->library) != 0)
        throw Error("text: FreeType failed to initialise");
    if (FT_New_Face(impl_->library, impl_->file.c_str(), 0, &impl_->face) != 0) {
        FT_Done_FreeType(impl_->library);
        throw Error("text: FreeType cannot read the font '" + impl_->file + "'");
    }
    FT_Set_Pixel_Sizes(impl_->face, 0, static_cast<FT_UInt>(std::max(pixelSize, 1)));
    const FT_Size_Metrics& m = impl_->face->size->metrics;
    impl_->ascent = static_cast<int>((m.ascender + 63) >> 6);
    impl_->descent = static_cast<int>((-m.descender + 63) >> 6);
    impl_->lineHeight = impl_->ascent + impl_->descent;
}

TextRenderer::~TextRenderer() {
    FT_Done_Face(impl_->face);
    FT_Done_FreeType(impl_->library);
}

int TextRenderer::lineHeight() const {
    return impl_->lineHeight;
}
const std::string& TextRenderer::fontFile() const {
    return impl_->file;
}

TextBitmap TextRenderer::render(const std::string& utf8) const {
    FT_Face face = impl_->face;
    const std::vector<char32_t> codes = decodeUtf8(utf8);
    // Two passes: pen positions (with kerning) for the width, then the glyphs.
    struct Placed {
        FT_UInt glyph;
        long penX;  // 26.6
    };
    std::vector<Placed> placed;
    long pen = 0;
    FT_UInt previous = 0;
    int left = 0, right = 0;
    for (const char32_t code : codes) {
        const FT_UInt glyph = FT_Get_Char_Index(face, code);
        if (previous && glyph && FT_HAS_KERNING(face)) {
            FT_Vector kerning;
            FT_Get_Kerning(face, previous, glyph, FT_KERNING_DEFAULT, &kerning);
            pen += kerning.x;
        }
        if (FT_Load_Glyph(face, glyph, FT_LOAD_DEFAULT) != 0)
            continue;
        placed.push_back({glyph, pen});
        const FT_Glyph_Metrics& gm = face->glyph->metrics;
        left = std::min(left, static_cast<int>((pen + gm.horiBearingX) >> 6));
        right = std::max(right, static_cast<int>((pen + gm.horiBearingX + gm.width + 63) >> 6));
        pen += face->glyph->advance.x;
        previous = glyph;
    }
    right = std::max(right, static_cast<int>((pen + 63) >> 6));
    TextBitmap bitmap;
    bitmap.width = std::max(right - left, 1);
    bitmap.height = impl_->lineHeight;
    bitmap.baseline = impl_->ascent;
    bitmap.coverage.assign(static_cast<std::size_t>(bitmap.width) * bitmap.height, 0.0f);
    for (const Placed& p : placed) {
        if (FT_Load_Glyph(face, p.glyph, FT_LOAD_RENDER) != 0)
            continue;
        const FT_GlyphSlot slot = face->glyph;
        const FT_Bitmap& b = slot->bitmap;
        const int x0 = static_cast<int>(p.penX >> 6) + slot->bitmap_left - left;
        const int y0 = bitmap.baseline - slot->bitmap_top;
        for (unsigned row = 0; row < b.rows; ++row) {
            const int y = y0 + static_cast<int>(row);
            if (y < 0 || y >= bitmap.height)
                continue;
            for (unsigned col = 0; col < b.width; ++col) {
                const int x = x0 + static_cast<int>(col);
                if (x < 0 || x >= bitmap.width)
                    continue;
                float& c = bitmap.coverage[static_cast<std::size_t>(y) * bitmap.width + x];
                c = std::min(1.0f, c + b.buffer[row * b.pitch + col] / 255.0f);
            }
        }
    }
    return bitmap;
}

}  // namespace strata
