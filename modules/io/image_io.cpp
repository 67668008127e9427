#include "image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <png.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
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
    return text.empty() ? std::string("unknown error") : text;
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

// PNG and OpenEXR through their own libraries (libpng's simplified API, OpenEXR's
// Imf::OutputFile and Imf::InputFile): Strata writes and reads no other image format, and
// OpenImageIO, which did this before, loads some 170 libraries into every process (OpenVDB,
// GDAL, OpenCV...): 130 MB of resident memory and 0.3 s at every start, on every rank of a job.

// The whole file, encoded in memory, so that writeOutputFile sees every byte and a full disk is
// an error.
std::string encodePng(const Image& image, const std::string& path) {
    const std::vector<std::uint8_t> bytes = toSrgb8(image);
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(image.width);
    png.height = static_cast<png_uint_32>(image.height);
    png.format = PNG_FORMAT_RGBA;  // 8-bit sRGB, straight alpha: as toSrgb8 encodes
    png_alloc_size_t size = 0;
    auto fail = [&]() {
        const std::string reason = png.message[0] ? png.message : "libpng failed";
        png_image_free(&png);
        return Error("cannot write '" + path + "': " + reason);
    };
    if (!png_image_write_to_memory(&png, nullptr, &size, 0, bytes.data(), 0, nullptr))
        throw fail();
    std::string out(size, '\0');
    if (!png_image_write_to_memory(&png, out.data(), &size, 0, bytes.data(), 0, nullptr))
        throw fail();
    out.resize(size);
    return out;
}

// R, G, B, A (premultiplied) and Z as 32-bit float, ZIP compressed (lossless).
std::string encodeExr(const Image& image, const std::string& path) {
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
    Imf::Header header(image.width, image.height);
    header.compression() = Imf::ZIP_COMPRESSION;
    Imf::FrameBuffer frame;
    const std::size_t pixel = 5 * sizeof(float);
    const std::size_t row = pixel * static_cast<std::size_t>(image.width);
    const char* channels[] = {"R", "G", "B", "A", "Z"};
    for (int c = 0; c < 5; ++c) {
        header.channels().insert(channels[c], Imf::Channel(Imf::FLOAT));
        frame.insert(channels[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(values.data() + c),
                                             pixel, row));
    }
    try {
        Imf::StdOSStream stream;
        {
            // The destructor writes the line offset table: the file is complete after it.
            Imf::OutputFile file(stream, header, 1);
            file.setFrameBuffer(frame);
            file.writePixels(image.height);
        }
        return stream.str();
    } catch (const std::exception& e) {
        throw Error("cannot write '" + path + "': OpenEXR: " + trimmed(e.what()));
    }
}

std::string encode(const Image& image, const std::string& path, ImageFormat format) {
    return format == ImageFormat::Png ? encodePng(image, path) : encodeExr(image, path);
}

bool startsWith(const std::string& path, const unsigned char* magic, std::size_t count) {
    char head[8] = {};
    std::ifstream in(path, std::ios::binary);
    return in.read(head, std::streamsize(count)) &&
           std::equal(magic, magic + count, reinterpret_cast<const unsigned char*>(head));
}

// A .exr name (any case) or the OpenEXR magic number (an EXR named .png is read as EXR).
bool looksLikeExr(const std::string& path) {
    static const unsigned char magic[4] = {0x76, 0x2f, 0x31, 0x01};
    return lowerExtension(path) == ".exr" || startsWith(path, magic, 4);
}

bool looksLikePng(const std::string& path) {
    static const unsigned char magic[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    return startsWith(path, magic, 8);
}

void checkClaim(int width, int height, int channels,
                const std::function<Error(const std::string&)>& fail) {
    if (width < 1 || height < 1)
        throw fail("unsupported image size " + std::to_string(width) + "x" +
                   std::to_string(height));
    // The header's size before anything is allocated (a hostile header claims any size).
    SizeClaim claim;
    claim.times(static_cast<std::uint64_t>(width))
        .times(static_cast<std::uint64_t>(height), "pixels")
        .times(static_cast<std::uint64_t>(channels), "channels")
        .times(sizeof(float), "bytes");
    if (auto problem = allocationProblem(claim))
        throw fail(*problem);
}

// PNG: 8-bit files as stored (sRGB-encoded straight alpha, decoded here as writeImage encodes);
// 16-bit files as libpng's linear premultiplied 16-bit values. Grey, palette and files without
// alpha become RGBA (alpha 1); a gAMA or sRGB chunk is honoured by libpng.
Image readPng(const std::string& path, const std::function<Error(const std::string&)>& fail) {
    png_image png{};
    png.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&png, path.c_str()))
        throw fail(png.message[0] ? png.message : "not a PNG file");
    struct Free {
        png_image* p;
        ~Free() { png_image_free(p); }
    } release{&png};
    if (png.width > std::uint32_t(std::numeric_limits<int>::max()) ||
        png.height > std::uint32_t(std::numeric_limits<int>::max()))
        throw fail("unsupported image size " + std::to_string(png.width) + "x" +
                   std::to_string(png.height));
    const int width = int(png.width), height = int(png.height);
    checkClaim(width, height, 4, fail);
    const bool wide = (png.format & PNG_FORMAT_FLAG_LINEAR) != 0;
    png.format = wide ? PNG_FORMAT_LINEAR_RGB_ALPHA : PNG_FORMAT_RGBA;
    Image image(width, height);
    if (wide) {
        std::vector<std::uint16_t> values(image.color.size() * 4);
        if (!png_image_finish_read(&png, nullptr, values.data(), 0, nullptr))
            throw fail(png.message);
        for (std::size_t i = 0; i < image.color.size(); ++i)
            for (int k = 0; k < 4; ++k)
                image.color[i][k] = float(values[i * 4 + std::size_t(k)]) / 65535.0f;
        return image;
    }
    std::vector<std::uint8_t> bytes(image.color.size() * 4);
    if (!png_image_finish_read(&png, nullptr, bytes.data(), 0, nullptr))
        throw fail(png.message);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        glm::vec4 c;
        for (int k = 0; k < 4; ++k)
            c[k] = float(bytes[i * 4 + std::size_t(k)]) / 255.0f;
        for (int k = 0; k < 3; ++k)
            c[k] = srgbToLinear(c[k]) * c.a;
        image.color[i] = c;
    }
    return image;
}

// OpenEXR: the channels as stored (premultiplied linear): R, G, B (or a grey Y, else the first
// channel), A and Z where present, over the data window.
Image readExr(const std::string& path, const std::function<Error(const std::string&)>& fail) {
    try {
        Imf::InputFile file(path.c_str(), 1);
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        const long long w = (long long)window.max.x - window.min.x + 1;
        const long long h = (long long)window.max.y - window.min.y + 1;
        if (w < 1 || h < 1 || w > std::numeric_limits<int>::max() ||
            h > std::numeric_limits<int>::max())
            throw fail("unsupported image size " + std::to_string(w) + "x" + std::to_string(h));
        const Imf::ChannelList& channels = header.channels();
        const auto has = [&](const char* name) { return channels.findChannel(name) != nullptr; };
        std::string grey;
        if (!(has("R") && has("G") && has("B"))) {
            if (has("Y"))
                grey = "Y";
            else if (channels.begin() != channels.end())
                grey = channels.begin().name();
            else
                throw fail("the image has no channels");
        }
        for (auto c = channels.begin(); c != channels.end(); ++c) {
            if (c.channel().xSampling != 1 || c.channel().ySampling != 1)
                throw fail(std::string("channel ") + c.name() +
                           " is subsampled, which is not supported");
        }
        const int width = int(w), height = int(h);
        checkClaim(width, height, 5, fail);
        Image image(width, height);
        const std::size_t pixels = image.color.size();
        // One float plane per channel read; (min.x, min.y) lands on element 0.
        const std::ptrdiff_t origin = std::ptrdiff_t(window.min.y) * width + window.min.x;
        std::vector<float> planes(pixels * 5);
        float* r = planes.data();
        float* g = r + pixels;
        float* b = g + pixels;
        float* a = b + pixels;
        float* z = a + pixels;
        Imf::FrameBuffer frame;
        const auto slice = [&](const std::string& name, float* plane, double fill) {
            frame.insert(
                name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(plane - origin), sizeof(float),
                                 sizeof(float) * std::size_t(width), 1, 1, fill));
        };
        // Alpha: A, or in a grey file of two channels the other one (unless it is Z); absent,
        // OpenEXR fills in 1. Z absent: +inf.
        std::string alpha = "A";
        if (!grey.empty() && !has("A")) {
            int count = 0;
            std::string other;
            for (auto c = channels.begin(); c != channels.end(); ++c, ++count)
                if (grey != c.name())
                    other = c.name();
            if (count == 2 && other != "Z")
                alpha = other;
        }
        if (grey.empty()) {
            slice("R", r, 0.0);
            slice("G", g, 0.0);
            slice("B", b, 0.0);
        } else {
            slice(grey, r, 0.0);
        }
        slice(alpha, a, 1.0);
        slice("Z", z, std::numeric_limits<float>::infinity());
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
        for (std::size_t i = 0; i < pixels; ++i) {
            image.color[i] = grey.empty() ? glm::vec4(r[i], g[i], b[i], a[i])
                                          : glm::vec4(r[i], r[i], r[i], a[i]);
            image.depth[i] = z[i];
        }
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw fail("OpenEXR: " + std::string(e.what()));
    }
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
        writeOutputFile(path, encode(image, path, format));
    } catch (const Error& e) {
        throw Error(who + ": " + e.what());
    }
}

std::string encodeImage(const Image& image, ImageFormat format, const std::string& name) {
    checkImage(image, name);
    return encode(image, name, format);
}

Image readImage(const std::string& path, const std::string& who) {
    const std::function<Error(const std::string&)> fail = [&](const std::string& reason) {
        return Error(who + ": cannot read '" + path + "': " + trimmed(reason));
    };
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
        throw fail("file not found");
    }
    if (looksLikeExr(path)) {
        // OpenEXR allocates what a header claims before it finds that the file does not hold
        // it: the header is walked first (exr_check.h).
        try {
            checkExrFile(path);
        } catch (const Error& e) {
            throw fail(e.what());
        }
        return readExr(path, fail);
    }
    if (looksLikePng(path))
        return readPng(path, fail);
    throw fail("not a PNG or OpenEXR file (the formats Strata reads)");
}

}  // namespace strata
