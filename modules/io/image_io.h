#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data/image.h"

namespace strata {

enum class ImageFormat { Png, Exr };

// "png" or "exr"; anything else throws Error listing both.
ImageFormat imageFormatFromName(const std::string& name);
// ".png" / ".exr"
std::string imageFormatExtension(ImageFormat format);

// Writes an Image (premultiplied linear RGBA, row 0 at the top) with libpng or OpenEXR:
//  - PNG: 8-bit RGBA as viewers expect it: colour un-premultiplied (PNG alpha is straight),
//    clamped to [0, 1] and sRGB-encoded; alpha stored linearly. Depth is not stored.
//  - EXR: 32-bit float R, G, B, A (premultiplied, the OpenEXR convention) and Z = Image::depth
//    (+inf where nothing was hit). Values round-trip exactly.
// The file is encoded in memory and written by writeOutputFile: it appears whole or not at
// all, a full disk is an error, and a device or FIFO target is written, never replaced. Errors:
// "<who>: cannot write '<path>': <reason>".
void writeImage(const Image& image, const std::string& path, ImageFormat format,
                const std::string& who = "ImageWriter");

// The whole file writeImage would write, in memory (`name` stands for the path in messages).
std::string encodeImage(const Image& image, ImageFormat format, const std::string& name);
// The pixels of a PNG as writeImage stores them: 8-bit RGBA per pixel, rows from the top,
// colour un-premultiplied, clamped and sRGB-encoded, alpha linear.
std::vector<std::uint8_t> toSrgb8(const Image& image);

// Reads a PNG or OpenEXR file (told apart by the name .exr or the magic numbers) back as
// premultiplied linear RGBA (the inverse of writeImage): OpenEXR files as stored (premultiplied
// linear; Z, if present, becomes depth; grey files from Y or their first channel); 8-bit PNG as
// sRGB-encoded straight alpha, 16-bit PNG through libpng's linear conversion (a gAMA or sRGB
// chunk honoured). Missing channels: alpha 1, depth +inf; one- and two-channel files are grey
// (and alpha). Errors: "<who>: cannot read '<path>': <reason>", "not a PNG or OpenEXR file" for
// any other format.
Image readImage(const std::string& path, const std::string& who = "ImageReader");

}  // namespace strata
