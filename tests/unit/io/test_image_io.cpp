#include "io/image_io.h"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "io/srgb.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;

constexpr int kWidth = 16, kHeight = 8;
constexpr float kInf = std::numeric_limits<float>::infinity();

// A colour gradient across x, another across y, and coverage growing along the diagonal from
// fully transparent (top left) to opaque (bottom right); premultiplied like every Image.
Image gradientImage() {
    Image image(kWidth, kHeight);
    for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
            const float alpha =
                static_cast<float>(x + y) / static_cast<float>(kWidth + kHeight - 2);
            const glm::vec3 straight(static_cast<float>(x) / (kWidth - 1),
                                     static_cast<float>(y) / (kHeight - 1), 0.5f);
            image.at(x, y) = glm::vec4(straight * alpha, alpha);
            image.depth[static_cast<std::size_t>(y) * kWidth + x] =
                (x % 5 == 0) ? kInf : 0.5f + 0.25f * x + 3.0f * y;
        }
    }
    return image;
}

std::vector<std::string> filesIn(const TempDir& dir) {
    std::vector<std::string> names;
    for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
        names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
}

TEST(ImageIo, FormatNames) {
    EXPECT_EQ(imageFormatFromName("png"), ImageFormat::Png);
    EXPECT_EQ(imageFormatFromName("exr"), ImageFormat::Exr);
    EXPECT_EQ(errorMessage([] { imageFormatFromName("jpg"); }),
              "unknown image format 'jpg' (formats: png, exr)");
    EXPECT_EQ(imageFormatExtension(ImageFormat::Png), ".png");
    EXPECT_EQ(imageFormatExtension(ImageFormat::Exr), ".exr");
}

TEST(ImageIo, ExrRoundTripIsExactIncludingDepth) {
    TempDir dir;
    const Image image = gradientImage();
    const std::string path = dir.file("render.exr");
    writeImage(image, path, ImageFormat::Exr);
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"render.exr"});

    const Image back = readImage(path);
    ASSERT_EQ(back.width, kWidth);
    ASSERT_EQ(back.height, kHeight);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        ASSERT_EQ(back.color[i], image.color[i]) << "pixel " << i;
        ASSERT_EQ(back.depth[i], image.depth[i]) << "pixel " << i;
    }

    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in);
    const auto& spec = in->spec();
    std::vector<std::string> channels(spec.channelnames.begin(), spec.channelnames.end());
    std::sort(channels.begin(), channels.end());
    EXPECT_EQ(channels, (std::vector<std::string>{"A", "B", "G", "R", "Z"}));
    EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT);
}

// PNG holds 8-bit sRGB-encoded straight colour: the only loss is rounding each encoded value to
// the nearest of 255 steps, i.e. at most half a step in sRGB space (plus float noise), and the
// same for alpha. Fully transparent pixels carry no colour.
TEST(ImageIo, PngRoundTripWithinHalfAnSrgbStep) {
    TempDir dir;
    const Image image = gradientImage();
    const std::string path = dir.file("render.png");
    writeImage(image, path, ImageFormat::Png);
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"render.png"});

    const Image back = readImage(path);
    ASSERT_EQ(back.width, kWidth);
    ASSERT_EQ(back.height, kHeight);
    constexpr float kTolerance = 0.5f / 255.0f + 1e-5f;
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        const glm::vec4 want = image.color[i], got = back.color[i];
        ASSERT_NEAR(got.a, want.a, kTolerance) << "pixel " << i;
        if (want.a == 0.0f) {
            EXPECT_EQ(got, glm::vec4(0.0f)) << "pixel " << i;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            ASSERT_NEAR(linearToSrgb(got[k] / got.a), linearToSrgb(want[k] / want.a), kTolerance)
                << "pixel " << i << " channel " << k;
        }
        EXPECT_EQ(back.depth[i], kInf);  // PNG stores no depth
    }
}

TEST(ImageIo, PngBytesAreStraightSrgb) {
    TempDir dir;
    Image image(2, 1);
    image.at(0, 0) = glm::vec4(0.25f, 0.0f, 0.5f, 0.5f);  // straight (0.5, 0, 1) at half coverage
    image.at(1, 0) = glm::vec4(1.0f);
    const std::string path = dir.file("two.png");
    writeImage(image, path, ImageFormat::Png);

    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    ASSERT_TRUE(in);
    ASSERT_EQ(in->spec().nchannels, 4);
    EXPECT_EQ(in->spec().format, OIIO::TypeDesc::UINT8);
    std::uint8_t bytes[8] = {};
    ASSERT_TRUE(in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, bytes));
    // linear 0.5 is sRGB 0.7354 -> 188; alpha 0.5 -> 128 (rounded to nearest)
    EXPECT_EQ(std::vector<int>(bytes, bytes + 8),
              (std::vector<int>{188, 0, 255, 128, 255, 255, 255, 255}));
}

TEST(ImageIo, MissingDirectoryLeavesNothing) {
    TempDir dir;
    const std::string path = (dir.path() / "missing" / "x.png").string();
    EXPECT_EQ(errorMessage([&] { writeImage(gradientImage(), path, ImageFormat::Png); }),
              "ImageWriter: cannot write '" + path + "': folder '" +
                  (dir.path() / "missing").string() + "' does not exist");
    EXPECT_TRUE(filesIn(dir).empty());
}

TEST(ImageIo, FailureAfterWritingRemovesTheTemporary) {
    TempDir dir;
    // A directory where the file should go: OIIO writes the temporary fine, the rename fails.
    const std::string path = dir.file("taken.exr");
    std::filesystem::create_directory(path);
    const std::string message =
        errorMessage([&] { writeImage(gradientImage(), path, ImageFormat::Exr, "final"); });
    EXPECT_EQ(message.rfind("final: cannot write '" + path + "': ", 0), 0u) << message;
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"taken.exr"});
    EXPECT_TRUE(std::filesystem::is_directory(path));
}

TEST(ImageIo, InvalidImageIsRefused) {
    TempDir dir;
    const std::string path = dir.file("empty.png");
    EXPECT_EQ(errorMessage([&] { writeImage(Image(), path, ImageFormat::Png); }),
              "ImageWriter: cannot write '" + path + "': the image is 0x0");
    Image broken(4, 4);
    broken.color.pop_back();
    EXPECT_EQ(errorMessage([&] { writeImage(broken, path, ImageFormat::Exr); }),
              "ImageWriter: cannot write '" + path +
                  "': the image has 15 colours and 16 depths for 4x4 pixels");
    EXPECT_TRUE(filesIn(dir).empty());
}

TEST(ImageIo, OverwritesAnExistingFile) {
    TempDir dir;
    const std::string path = dir.file("again.png");
    test::writeText(path, "old");
    writeImage(gradientImage(), path, ImageFormat::Png);
    EXPECT_EQ(readImage(path).width, kWidth);
    EXPECT_EQ(filesIn(dir), std::vector<std::string>{"again.png"});
}

TEST(ImageIo, ReadErrors) {
    TempDir dir;
    const std::string missing = dir.file("none.png");
    EXPECT_EQ(errorMessage([&] { readImage(missing); }),
              "ImageReader: cannot read '" + missing + "': file not found");
    const std::string garbage = dir.file("garbage.png");
    test::writeText(garbage, "not a png at all");
    const std::string message = errorMessage([&] { readImage(garbage, "reference"); });
    EXPECT_EQ(message, "reference: cannot read '" + garbage +
                           "': not a PNG or OpenEXR file (the formats Strata reads)");
    // A PNG signature with nothing after it: libpng's own reason.
    const std::string cut = dir.file("cut.png");
    test::writeText(cut, std::string("\x89PNG\r\n\x1a\n", 8));
    const std::string cutMessage = errorMessage([&] { readImage(cut); });
    EXPECT_EQ(cutMessage.rfind("ImageReader: cannot read '" + cut + "': ", 0), 0u) << cutMessage;
    EXPECT_GT(cutMessage.size(), ("ImageReader: cannot read '" + cut + "': ").size());
    EXPECT_EQ(cutMessage.find('\n'), std::string::npos) << cutMessage;
}

TEST(ImageIo, HugeImageIsRefusedBeforeReading) {
    TempDir dir;
    const std::string path = dir.file("big.png");
    writeImage(gradientImage(), path, ImageFormat::Png);
    const test::ScopedEnv limit("STRATA_MAX_ALLOCATION", "16");
    const std::string message = errorMessage([&] { readImage(path); });
    EXPECT_NE(message.find("ImageReader: cannot read '" + path + "': header claims "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("more than the allocation limit of 16 bytes"), std::string::npos)
        << message;
}

}  // namespace
}  // namespace strata
