#pragma once

#include <string>

#include "data/deep_image.h"

namespace strata {

// Deep OpenEXR through OpenEXR's own API (Imf::DeepScanLineOutputFile / InputFile): one part,
// deep scanline, ZIPS compression (lossless, one line per block), 32-bit float channels
//   R, G, B, A   premultiplied linear colour and alpha (OpenEXR's convention)
//   Z, ZBack     the sample's ray-depth interval (Image::depth's space); Z == ZBack for points
// with the samples of each pixel front to back, as DeepImage holds them (a tidy image). The
// background is not a sample: a compositor adds it. Values round-trip exactly.

// The whole file in memory (`name` stands for the path in messages); throws Error
// "cannot write '<name>': <reason>" for an image whose offsets do not match its pixels.
std::string encodeDeepExr(const DeepImage& image, const std::string& name);

// Encodes and writes through writeOutputFile (a temporary file renamed over the target, so no
// half-written file is ever seen). Errors: "<who>: cannot write '<path>': <reason>".
void writeDeepExr(const DeepImage& image, const std::string& path,
                  const std::string& who = "DeepImageWriter");

// Reads a deep scanline file (after exr_check's walk of the header, and the sample total
// against the allocation limit). Needs channels R, G, B, A and Z (ZBack defaults to Z); any
// pixel type, read as float. Errors: "<who>: cannot read '<path>': <reason>", e.g. "not a deep
// scanline image" for a flat EXR.
DeepImage readDeepExr(const std::string& path, const std::string& who = "DeepImageReader");

}  // namespace strata
