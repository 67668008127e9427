#include "image_io.h"

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/output_file.h"
#include "exr_check.h"
#include "reader_support.h"
#include "srgb.h"

namespace strata {
namespace {

std::string trimmed(std::string text) {
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) {
        text.pop_back();
    }
    return text.empty() ? std::string("unknown OpenImageIO error") : text;
}

// NaN lands on 0, so a broken pixel cannot turn into undefined behaviour in the cast.
std::uint8_t toByte(float unit) {
    const float v = unit > 0.0f ? (unit < 1.0f ? unit : 1.0f) : 0.0f;
    return static_cast<std::uint8_t>(std::lround(v * 255.0f));
}

void checkImage(const Image& image, const std::string& path) {
    const auto pixels = static_cast<std::size_t>(std::max(image.width, 0)) *
                        static_cast<std::size_t>(std::max(image.height, 0));
    if (image.width < 1 || image.height < 1) {
        throw Error("cannot write '" + path + "': the image is " + std::to_string(image.width) +
                    "x" + std::to_string(image.height));
    }
    if (image.color.size() != pixels || (!image.depth.empty() && image.depth.size() != pixels)) {
        throw Error("cannot write '" + path + "': the image has " +
                    std::to_string(image.color.size()) + " colours and " +
                    std::to_string(image.depth.size()) + " depths for " +
                    std::to_string(image.width) + "x" + std::to_string(image.height) + " pixels");
    }
}

}  // namespace

// PNG stores straight (unassociated) alpha and, by convention, sRGB-encoded colour.
std::vector<std::uint8_t> toSrgb8(const Image& image) {
    std::vector<std::uint8_t> bytes(image.color.size() * 4);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        const glm::vec4& c = image.color[i];
        const float alpha = c.a > 0.0f ? std::min(c.a, 1.0f) : 0.0f;
        for (int k = 0; k < 3; ++k) {
            // Colour brighter than its coverage (additive light) cannot be stored straight; it
            // clamps to white.
            const float straight = alpha > 0.0f ? c[k] / alpha : 0.0f;
            bytes[i * 4 + k] =
                toByte(linearToSrgb(straight > 0.0f ? std::min(straight, 1.0f) : 0.0f));
        }
        bytes[i * 4 + 3] = toByte(alpha);
    }
    return bytes;
}

namespace {

std::vector<float> encodeExr(const Image& image) {
    std::vector<float> values(image.color.size() * 5);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        const glm::vec4& c = image.color[i];
        values[i * 5 + 0] = c.r;
        values[i * 5 + 1] = c.g;
        values[i * 5 + 2] = c.b;
        values[i * 5 + 3] = c.a;
        values[i * 5 + 4] =
            image.depth.empty() ? std::numeric_limits<float>::infinity() : image.depth[i];
    }
    return values;
}

// Encodes the whole file in memory (OIIO's IOVecOutput), so that writeOutputFile sees every
// byte: OpenImageIO's own file output does not report a full disk for every format.
std::string encodeWithOiio(const Image& image, const std::string& path, ImageFormat format) {
    auto fail = [&](const std::string& reason) {
        return Error("cannot write '" + path + "': " + trimmed(reason));
    };
    // The format comes from the caller, not from the file name's extension.
    auto out = OIIO::ImageOutput::create(format == ImageFormat::Png ? "png" : "openexr");
    if (!out) {
        throw fail(OIIO::geterror());
    }
    const bool png = format == ImageFormat::Png;
    OIIO::ImageSpec spec(image.width, image.height, png ? 4 : 5,
                         png ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    spec.alpha_channel = 3;
    if (png) {
        spec.channelnames = {"R", "G", "B", "A"};
        // The bytes are already straight alpha; without this OIIO would divide by alpha again.
        spec.attribute("oiio:UnassociatedAlpha", 1);
        spec.attribute("oiio:ColorSpace", "sRGB");
    } else {
        spec.channelnames = {"R", "G", "B", "A", "Z"};
        spec.z_channel = 4;
        spec.attribute("oiio:ColorSpace", "Linear");
    }
    std::vector<unsigned char> buffer;
    OIIO::Filesystem::IOVecOutput memory(buffer);
    if (!out->set_ioproxy(&memory)) {
        throw fail("OpenImageIO cannot encode " + std::string(png ? "PNG" : "EXR") +
                   " into memory: " + out->geterror());
    }
    if (!out->open(path, spec)) {
        throw fail(out->geterror());
    }
    bool written = false;
    if (png) {
        const auto bytes = toSrgb8(image);
        written = out->write_image(OIIO::TypeDesc::UINT8, bytes.data());
    } else {
        const auto values = encodeExr(image);
        written = out->write_image(OIIO::TypeDesc::FLOAT, values.data());
    }
    if (!written) {
        throw fail(out->geterror());
    }
    if (!out->close()) {
        throw fail(out->geterror());
    }
    return std::string(buffer.begin(), buffer.end());
}

// A .exr name (any case) or the OpenEXR magic number: OpenImageIO picks its reader by the name
// and, when that one refuses the file, tries the others, so an EXR named .png reaches OpenEXR
// too.
bool looksLikeExr(const std::string& path) {
    if (lowerExtension(path) == ".exr") {
        return true;
    }
    char magic[4] = {};
    std::ifstream in(path, std::ios::binary);
    return in.read(magic, sizeof magic) && magic[0] == 0x76 && magic[1] == 0x2f &&
           magic[2] == 0x31 && magic[3] == 0x01;
}

int channelIndex(const OIIO::ImageSpec& spec, const char* name) {
    for (int c = 0; c < spec.nchannels; ++c) {
        if (spec.channelnames[c] == name) {
            return c;
        }
    }
    return -1;
}

bool declaredLinear(const OIIO::ImageSpec& spec) {
    std::string space = spec.get_string_attribute("oiio:ColorSpace");
    std::transform(space.begin(), space.end(), space.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return space == "linear" || space == "lin_srgb" || space == "scene_linear";
}

}  // namespace

ImageFormat imageFormatFromName(const std::string& name) {
    if (name == "png") {
        return ImageFormat::Png;
    }
    if (name == "exr") {
        return ImageFormat::Exr;
    }
    throw Error("unknown image format '" + name + "' (formats: png, exr)");
}

std::string imageFormatExtension(ImageFormat format) {
    return format == ImageFormat::Png ? ".png" : ".exr";
}

void writeImage(const Image& image, const std::string& path, ImageFormat format,
                const std::string& who) {
    try {
        checkImage(image, path);
        writeOutputFile(path, encodeWithOiio(image, path, format));
    } catch (const Error& e) {
        throw Error(who + ": " + e.what());
    }
}

std::string encodeImage(const Image& image, ImageFormat format, const std::string& name) {
    checkImage(image, name);
    return encodeWithOiio(image, name, format);
}

Image readImage(const std::string& path, const std::string& who) {
    auto fail = [&](const std::string& reason) {
        return Error(who + ": cannot read '" + path + "': " + trimmed(reason));
    };
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw fail("file not found");
    }
    // OpenEXR allocates what a header claims before it finds that the file does not hold it:
    // the header is walked first (exr_check.h).
    if (looksLikeExr(path)) {
        try {
            checkExrFile(path);
        } catch (const Error& e) {
            throw fail(e.what());
        }
    }
    // Straight-alpha files (PNG) are returned as stored, so the sRGB decoding below sees the
    // file's values rather than OIIO's premultiplication of encoded values.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
        throw fail(OIIO::geterror());
    }
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width < 1 || spec.height < 1 || spec.depth > 1) {
        throw fail("unsupported image size " + std::to_string(spec.width) + "x" +
                   std::to_string(spec.height) + "x" + std::to_string(spec.depth));
    }
    const int nchannels = spec.nchannels;
    if (nchannels < 1)
        throw fail("the image has no channels");
    // The header's size before anything is allocated (a hostile header claims any size).
    SizeClaim claim;
    claim.times(static_cast<std::uint64_t>(spec.width))
        .times(static_cast<std::uint64_t>(spec.height), "pixels")
        .times(static_cast<std::uint64_t>(nchannels), "channels")
        .times(sizeof(float), "bytes");
    if (auto problem = allocationProblem(claim))
        throw fail(*problem);
    std::vector<float> values(static_cast<std::size_t>(spec.width) * spec.height * nchannels);
    if (!in->read_image(0, 0, 0, nchannels, OIIO::TypeDesc::FLOAT, values.data())) {
        throw fail(in->geterror());
    }
    const bool exr = std::string(in->format_name()) == "openexr";
    in->close();

    int r = channelIndex(spec, "R"), g = channelIndex(spec, "G"), b = channelIndex(spec, "B");
    int a = spec.alpha_channel >= 0 ? spec.alpha_channel : channelIndex(spec, "A");
    const int z = spec.z_channel >= 0 ? spec.z_channel : channelIndex(spec, "Z");
    if (r < 0 || g < 0 || b < 0) {
        // Grey ("Y" or an unnamed first channel), optionally with alpha second.
        const int y = channelIndex(spec, "Y") >= 0 ? channelIndex(spec, "Y") : 0;
        r = g = b = y;
        if (a < 0 && nchannels == 2 && z != 1) {
            a = 1;
        }
    }
    const bool straightAlpha = !exr && spec.get_int_attribute("oiio:UnassociatedAlpha", 0) != 0;
    const bool srgb = !exr && !declaredLinear(spec);

    Image image(spec.width, spec.height);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        const float* px = values.data() + i * nchannels;
        glm::vec4 c(px[r], px[g], px[b], a >= 0 ? px[a] : 1.0f);
        if (srgb) {
            for (int k = 0; k < 3; ++k) {
                c[k] = srgbToLinear(c[k]);
            }
        }
        if (straightAlpha) {
            c.r *= c.a;
            c.g *= c.a;
            c.b *= c.a;
        }
        image.color[i] = c;
        if (z >= 0) {
            image.depth[i] = px[z];
        }
    }
    return image;
}

}  // namespace strata
