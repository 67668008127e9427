#include "deep_exr.h"

#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineInputFile.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfStdIO.h>

#include <array>
#include <exception>
#include <filesystem>

#include "core/error.h"
#include "core/limits.h"
#include "core/output_file.h"
#include "exr_check.h"

namespace strata {
namespace {

// The channels in DeepSample's member order; OpenEXR sorts channel names itself.
constexpr std::array<const char*, 6> kChannels = {"R", "G", "B", "A", "Z", "ZBack"};

float* channelOf(DeepSample& s, std::size_t c) {
    return c < 4 ? &s.color[static_cast<int>(c)] : (c == 4 ? &s.z : &s.zBack);
}

}  // namespace

std::string encodeDeepExr(const DeepImage& image, const std::string& name) {
    if (image.width < 1 || image.height < 1)
        throw Error("cannot write '" + name + "': the deep image is " +
                    std::to_string(image.width) + "x" + std::to_string(image.height));
    if (!image.consistent())
        throw Error("cannot write '" + name + "': the deep image's " +
                    std::to_string(image.offsets.size()) + " offsets do not index its " +
                    std::to_string(image.samples.size()) + " samples for " +
                    std::to_string(image.width) + "x" + std::to_string(image.height) + " pixels");
    const std::size_t pixels = image.pixelCount();
    Imf::Header header(image.width, image.height);
    for (const char* channel : kChannels)
        header.channels().insert(channel, Imf::Channel(Imf::FLOAT));
    header.setType(Imf::DEEPSCANLINE);
    header.compression() = Imf::ZIPS_COMPRESSION;

    // OpenEXR reads each channel of each pixel through a pointer to the pixel's first sample
    // and a stride between samples: the interleaved DeepSamples are read in place.
    std::vector<unsigned> counts(pixels);
    std::array<std::vector<char*>, kChannels.size()> pointers;
    for (auto& p : pointers)
        p.resize(pixels);
    auto& samples = const_cast<std::vector<DeepSample>&>(image.samples);
    for (std::size_t p = 0; p < pixels; ++p) {
        counts[p] = static_cast<unsigned>(image.offsets[p + 1] - image.offsets[p]);
        for (std::size_t c = 0; c < kChannels.size(); ++c) {
            pointers[c][p] = counts[p] == 0
                                 ? nullptr
                                 : reinterpret_cast<char*>(channelOf(samples[image.offsets[p]], c));
        }
    }
    const std::size_t row = static_cast<std::size_t>(image.width);
    Imf::DeepFrameBuffer frame;
    frame.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()),
                                            sizeof(unsigned), sizeof(unsigned) * row));
    for (std::size_t c = 0; c < kChannels.size(); ++c) {
        frame.insert(kChannels[c],
                     Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers[c].data()),
                                    sizeof(char*), sizeof(char*) * row, sizeof(DeepSample)));
    }
    try {
        Imf::StdOSStream stream;
        {
            // The destructor writes the line offset table: the file is complete after it.
            Imf::DeepScanLineOutputFile file(stream, header, 1);
            file.setFrameBuffer(frame);
            file.writePixels(image.height);
        }
        return stream.str();
    } catch (const std::exception& e) {
        throw Error("cannot write '" + name + "': OpenEXR: " + e.what());
    }
}

void writeDeepExr(const DeepImage& image, const std::string& path, const std::string& who) {
    try {
        writeOutputFile(path, encodeDeepExr(image, path));
    } catch (const Error& e) {
        throw Error(who + ": " + e.what());
    }
}

DeepImage readDeepExr(const std::string& path, const std::string& who) {
    auto fail = [&](const std::string& reason) {
        return Error(who + ": cannot read '" + path + "': " + reason);
    };
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw fail("file not found");
    try {
        checkExrFile(path);
    } catch (const Error& e) {
        throw fail(e.what());
    }
    try {
        {
            // The header first: the deep reader refuses a flat file with OpenEXR's own words
            // ("Cannot find image attribute type").
            Imf::MultiPartInputFile parts(path.c_str(), 1);
            const Imf::Header& first = parts.header(0);
            if (!first.hasType() || first.type() != Imf::DEEPSCANLINE)
                throw fail(
                    "not a deep scanline image (a " +
                    std::string(first.hasType() && first.type() == Imf::DEEPTILE     ? "deep tiled"
                                : first.hasType() && first.type() == Imf::TILEDIMAGE ? "flat tiled"
                                                                                     : "flat") +
                    " image)");
        }
        Imf::DeepScanLineInputFile file(path.c_str(), 1);
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        DeepImage image;
        image.width = window.max.x - window.min.x + 1;
        image.height = window.max.y - window.min.y + 1;
        for (std::size_t c = 0; c < 5; ++c) {
            if (!header.channels().findChannel(kChannels[c]))
                throw fail(std::string("the deep image has no channel ") + kChannels[c] +
                           " (R, G, B, A and Z are needed)");
        }
        const bool hasZBack = header.channels().findChannel("ZBack") != nullptr;
        const std::size_t pixels = image.pixelCount();
        const std::size_t row = static_cast<std::size_t>(image.width);
        std::vector<unsigned> counts(pixels);
        // The frame buffer's slices are addressed by data-window coordinates: the base pointer
        // is shifted so that (min.x, min.y) lands on element 0.
        const std::ptrdiff_t origin =
            static_cast<std::ptrdiff_t>(window.min.y) * static_cast<std::ptrdiff_t>(row) +
            window.min.x;
        Imf::DeepFrameBuffer frame;
        frame.insertSampleCountSlice(Imf::Slice(Imf::UINT,
                                                reinterpret_cast<char*>(counts.data() - origin),
                                                sizeof(unsigned), sizeof(unsigned) * row));
        std::array<std::vector<char*>, kChannels.size()> pointers;
        for (std::size_t c = 0; c < kChannels.size(); ++c) {
            pointers[c].resize(pixels);
            if (c == 5 && !hasZBack)
                continue;
            frame.insert(
                kChannels[c],
                Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(pointers[c].data() - origin),
                               sizeof(char*), sizeof(char*) * row, sizeof(DeepSample)));
        }
        file.setFrameBuffer(frame);
        file.readPixelSampleCounts(window.min.y, window.max.y);
        image.offsets.assign(pixels + 1, 0);
        for (std::size_t p = 0; p < pixels; ++p)
            image.offsets[p + 1] = image.offsets[p] + counts[p];
        SizeClaim claim;
        claim.times(image.offsets.back(), "samples").times(sizeof(DeepSample), "bytes");
        if (auto problem = allocationProblem(claim))
            throw fail(*problem);
        image.samples.resize(image.offsets.back());
        for (std::size_t p = 0; p < pixels; ++p) {
            for (std::size_t c = 0; c < kChannels.size(); ++c) {
                pointers[c][p] =
                    counts[p] == 0
                        ? nullptr
                        : reinterpret_cast<char*>(channelOf(image.samples[image.offsets[p]], c));
            }
        }
        file.readPixels(window.min.y, window.max.y);
        if (!hasZBack) {
            for (DeepSample& s : image.samples)
                s.zBack = s.z;
        }
        return image;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw fail(std::string("OpenEXR: ") + e.what());
    }
}

}  // namespace strata
