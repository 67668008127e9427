// Images a scientist would publish (issue 14): colour map presets, the camera fit and the
// warning when nothing is in view, the colour legend with FreeType text (pixels against a
// reference), and VolumeWriter -> readVolume round trips.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "algorithm/text.h"
#include "core/logging.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "data/camera_fit.h"
#include "data/color_maps.h"
#include "data/data_properties.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"
#include "io/volume_reader.h"
#include "io/volume_writer.h"
#include "ports/fragment_list_port.h"
#include "processors/annotation/color_legend.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "render_fixture.h"

namespace strata {
namespace {

// ---- colour maps ---------------------------------------------------------------------------

TEST(ColorMaps, EndsAndMiddlesAreThePublishedColours) {
    // The electrostatics map: red at the low end (negative), white in the middle, blue at the
    // high end; exact, since its sRGB end points are 0 and 1.
    const TransferFunction tf = colorMapTransferFunction("electrostatics", {-3.0, 3.0}, {});
    EXPECT_EQ(glm::dvec3(tf.sample(-3.0)), glm::dvec3(1.0, 0.0, 0.0));
    EXPECT_EQ(glm::dvec3(tf.sample(0.0)), glm::dvec3(1.0, 1.0, 1.0));
    EXPECT_EQ(glm::dvec3(tf.sample(3.0)), glm::dvec3(0.0, 0.0, 1.0));
    // viridis's first and last entries (matplotlib: #440154 and #fde725) in linear RGB; the
    // hex codes are rounded to 8 bits, half a step is up to 5e-3 in linear RGB near 1.
    const auto linear = [](double srgb) {
        return srgb <= 0.04045 ? srgb / 12.92 : std::pow((srgb + 0.055) / 1.055, 2.4);
    };
    const glm::dvec3 first = sampleColorMap("viridis", 0.0);
    const glm::dvec3 last = sampleColorMap("viridis", 1.0);
    EXPECT_NEAR(first.r, linear(0x44 / 255.0), 5e-3);
    EXPECT_NEAR(first.b, linear(0x54 / 255.0), 5e-3);
    EXPECT_NEAR(last.r, linear(0xfd / 255.0), 5e-3);
    EXPECT_NEAR(last.g, linear(0xe7 / 255.0), 5e-3);
    // grey is an even ramp in sRGB.
    EXPECT_NEAR(sampleColorMap("grey", 0.5).g, linear(0.5), 1e-6);
    for (const char* name : {"viridis", "magma", "coolWarm", "grey", "electrostatics"})
        EXPECT_TRUE(isColorMap(name)) << name;
}

TEST(ColorMaps, PresetTransferFunctionsRoundTripAndCarryOpacity) {
    const Json j = Json::parse(
        R"({"preset": "electrostatics", "range": [-4, 4], "alpha": [[-4, 0.2], [-1, 0], [1, 0], [4, 0.2]]})");
    const TransferFunction tf = PropertyTraits<TransferFunction>::fromJson(j, "tf");
    EXPECT_EQ(PropertyTraits<TransferFunction>::toJson(tf), j);
    EXPECT_DOUBLE_EQ(tf.sample(-4.0).a, 0.2);
    EXPECT_DOUBLE_EQ(tf.sample(0.0).a, 0.0);
    EXPECT_DOUBLE_EQ(tf.sample(2.5).a, 0.1);
    tf.validate("tf");
    // One opacity holds everywhere.
    const TransferFunction constant = PropertyTraits<TransferFunction>::fromJson(
        Json::parse(R"({"preset": "magma", "range": [0, 16], "alpha": 0.5})"), "tf");
    EXPECT_DOUBLE_EQ(constant.sample(3.0).a, 0.5);
    EXPECT_DOUBLE_EQ(constant.sample(16.0).a, 0.5);
    try {
        PropertyTraits<TransferFunction>::fromJson(Json::parse(R"({"preset": "jet"})"), "tf");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "tf.preset: unknown colour map 'jet' (known: viridis, magma, coolWarm, grey, "
                     "electrostatics)");
    }
}

// ---- camera fit ----------------------------------------------------------------------------

struct FitCase {
    const char* name;
    Camera::Projection projection;
    double fovY;
    glm::dvec3 direction;
    double aspect;
};

class CameraFit : public ::testing::TestWithParam<FitCase> {};

// Every corner of the box projects inside the image and between the clip planes, the view
// direction is kept, and the fit is tight: some corner reaches the 5 % margin.
TEST_P(CameraFit, SeesEveryCornerOfTheBoxAndKeepsTheDirection) {
    const FitCase& c = GetParam();
    Camera camera;
    camera.projection = c.projection;
    camera.fovY = c.fovY;
    camera.from = glm::dvec3(0.0);
    camera.to = c.direction;
    camera.up = {0.0, 0.0, 1.0};
    camera.height = 1.0;
    Bounds box;
    box.extend({1000.0, -240.0, 35.0});
    box.extend({1090.0, -180.0, 47.0});
    const Camera fitted = fitCamera(camera, box, c.aspect);
    EXPECT_NEAR(glm::length(fitted.direction() - camera.direction()), 0.0, 1e-12);
    const glm::dmat4 clip = fitted.projectionMatrix(c.aspect) * fitted.viewMatrix();
    double extent = 0.0;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 p(i & 1 ? box.max.x : box.min.x, i & 2 ? box.max.y : box.min.y,
                           i & 4 ? box.max.z : box.min.z);
        const glm::dvec4 h = clip * glm::dvec4(p, 1.0);
        const glm::dvec3 ndc = glm::dvec3(h) / h.w;
        EXPECT_GT(h.w, 0.0);
        EXPECT_LE(std::abs(ndc.x), 1.0 / 1.05 + 1e-9) << i;
        EXPECT_LE(std::abs(ndc.y), 1.0 / 1.05 + 1e-9) << i;
        EXPECT_GT(ndc.z, -1.0) << i;
        EXPECT_LT(ndc.z, 1.0) << i;
        extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
    }
    EXPECT_GT(extent, 1.0 / 1.05 - 1e-6);
    EXPECT_TRUE(boundsInView(fitted, box, c.aspect));
    EXPECT_FALSE(boundsInView(
        camera.projection == Camera::Projection::Perspective ? fitted : fitted,
        [&] {
            Bounds behind;
            behind.extend(fitted.from - 50.0 * fitted.direction());
            behind.extend(fitted.from - 40.0 * fitted.direction());
            return behind;
        }(),
        c.aspect));
}

INSTANTIATE_TEST_SUITE_P(
    Cameras, CameraFit,
    ::testing::Values(
        FitCase{"perspective", Camera::Projection::Perspective, 30.0, {1.0, 0.2, -0.3}, 4.0 / 3.0},
        FitCase{"wide", Camera::Projection::Perspective, 120.0, {-0.3, 1.0, 0.1}, 1.0},
        FitCase{"tall", Camera::Projection::Perspective, 20.0, {0.0, 1.0, 0.0}, 0.5},
        FitCase{"orthographic", Camera::Projection::Orthographic, 30.0, {0.5, 0.5, -0.7}, 1.5}),
    [](const auto& row) { return std::string(row.param.name); });

// A quad far from the origin: the default camera (at z = 5, looking at the origin) sees nothing
// and the compositor warns; with fit the quad fills the view up to the margin and no covered
// pixel touches the border.
TEST(CameraFitRender, FramesAMeshTheDefaultCameraMisses) {
    Network network;
    auto& input = network.emplace<test::MeshInput>("mesh");
    auto& collect = network.emplace<FragmentCollector>("collect");
    auto& compose = network.emplace<HybridCompositor>("compose");
    auto& capture = network.emplace<test::ImageCapture>("capture");
    network.connect("mesh.mesh", "collect.meshes");
    network.connect("collect.fragments", "compose.fragments");
    network.connect("compose.image", "capture.image");
    auto mesh = test::quad(3.0, 0.0, {1.0f, 1.0f, 1.0f});
    for (auto& p : mesh->positions)
        p += glm::vec3(400.0f, -250.0f, 0.0f);
    mesh->opacity = 0.5f;
    input.set(mesh);
    collect.size().set({96, 96});

    std::vector<std::string> warnings;
    const auto previous = Log::setSink([&](const LogMessage& m) {
        if (m.level == LogLevel::Warn)
            warnings.push_back(m.source + ": " + m.text);
    });
    network.compile().run();
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0],
              "HybridCompositor 'compose': none of the 1 inputs lies in the camera's view, the "
              "image shows only the background (the camera is at (0, 0, 5) looking at (0, 0, "
              "0), the data spans (397, -253, 0) to (403, -247, 0); set the collector's fit, or "
              "strata run --fit)");
    EXPECT_EQ(compose.statistics()["visibleInputs"], 0);
    EXPECT_TRUE(compose.statistics().contains("warning"));

    warnings.clear();
    collect.property("fit")->setJson(true, "test");
    network.compile().run();
    Log::setSink(previous);
    EXPECT_TRUE(warnings.empty());
    EXPECT_FALSE(compose.statistics().contains("warning"));
    const Image& image = *capture.image;
    int covered = 0, border = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            if (image.at(x, y).r > 0.05f) {  // the background is black
                ++covered;
                border += (x == 0 || y == 0 || x == image.width - 1 || y == image.height - 1);
            }
        }
    }
    // The square fills 1 / 1.05 of the view's height: about 83 % of the pixels.
    EXPECT_GT(covered, 0.75 * 96 * 96);
    EXPECT_EQ(border, 0);
}

// A workspace whose collector names no camera gets fit on when loaded; one that sets a camera
// (every saved workspace) keeps it, and an explicit fit wins.
TEST(CameraFitWorkspace, OnOnlyWhereTheWorkspaceChoseNoCamera) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    const auto fitOf = [&](const std::string& properties) {
        Network network;
        Workspace::loadFromString(network, factory,
                                  R"({"strata": 1, "processors": [{"id": "c", "type": )"
                                  R"("FragmentCollector", "properties": )" +
                                      properties + "}]}",
                                  "test.json", ".");
        return network.find("c")->property("fit")->toJson().get<bool>();
    };
    EXPECT_TRUE(fitOf("{}"));
    EXPECT_FALSE(fitOf(R"({"camera": {"from": [0, 0, 9]}})"));
    EXPECT_FALSE(fitOf(R"({"fit": false})"));
    EXPECT_TRUE(fitOf(R"({"camera": {"from": [0, 0, 9]}, "fit": true})"));
}

// ---- legend --------------------------------------------------------------------------------

TEST(ColorLegendTicks, ValuesSpanTheRangeAndLabelsUseMinusSigns) {
    const auto v = ColorLegend::tickValues({-3.0, 3.0}, 7);
    ASSERT_EQ(v.size(), 7u);
    for (int i = 0; i < 7; ++i)
        EXPECT_DOUBLE_EQ(v[i], -3.0 + i);
    EXPECT_EQ(ColorLegend::tickLabel(-3.0, {-3, 3}), "\u22123");
    EXPECT_EQ(ColorLegend::tickLabel(0.0, {-3, 3}), "0");
    EXPECT_EQ(ColorLegend::tickLabel(12.5, {0, 25}), "12.5");
    const auto z = ColorLegend::tickValues({-0.3, 0.3}, 3);
    EXPECT_EQ(z[1], 0.0);  // not 5.5e-17
}

TEST(Text, RendersGlyphsWithTheDefaultFont) {
    const TextRenderer font(20);
    EXPECT_TRUE(std::filesystem::is_regular_file(font.fontFile()));
    const TextBitmap one = font.render("1");
    const TextBitmap three = font.render("111");
    EXPECT_GT(three.width, 2 * one.width);
    float ink = 0.0f;
    for (float c : one.coverage)
        ink += c;
    EXPECT_GT(ink, 10.0f);  // a "1" at 20 px covers a few dozen pixels
}

// A legend on a black image against a reference image (tests/gl/reference/legend.png), and
// independently: the bar's colour at each tick equals the map's colour at the tick's value, the
// statistics list the ticks, and each label has ink beside its tick.
TEST(ColorLegendRender, MatchesTheReferenceAndTheMap) {
    Network network;
    auto& capture = network.emplace<test::ImageCapture>("capture");
    auto& legend = network.emplace<ColorLegend>("legend");
    // A CPU image from code: an ImageOutport through a small processor.
    struct Black : Processor {
        explicit Black(std::string id) : Processor(std::move(id)), out("image") { addPort(out); }
        static const ProcessorInfo& processorInfo() {
            static const ProcessorInfo i{"Black", "Black", "Test", "A black image"};
            return i;
        }
        const ProcessorInfo& info() const override { return processorInfo(); }
        void process() override {
            auto image = std::make_shared<Image>(160, 120);
            for (auto& c : image->color)
                c = glm::vec4(0, 0, 0, 1);
            out.setData(image);
        }
        ImageOutport out;
    };
    network.add(std::make_unique<Black>("black"));
    network.connect("black.image", "legend.input");
    network.connect("legend.image", "capture.image");
    legend.property("colorMap")
        ->setJson(Json::parse(R"({"preset": "electrostatics", "range": [-3, 3]})"), "test");
    legend.property("title")->setJson("Potential", "test");
    legend.property("units")->setJson("kT/e", "test");
    legend.property("ticks")->setJson(3, "test");
    legend.property("position")->setJson("topLeft", "test");
    legend.property("length")->setJson(0.6, "test");
    network.compile().run();
    const Image& image = *capture.image;
    const Json stats = legend.statistics();
    ASSERT_EQ(stats["ticks"].size(), 3u);
    const TransferFunction tf = colorMapTransferFunction("electrostatics", {-3.0, 3.0}, {});
    const int barLeft = stats["bar"][0].get<int>();
    const int barTop = stats["bar"][1].get<int>();
    const int barWidth = stats["bar"][2].get<int>();
    const int length = stats["bar"][3].get<int>();
    EXPECT_EQ(length, 72);  // 0.6 of 120 rows
    for (int i = 0; i < 3; ++i) {
        const Json& tick = stats["ticks"][i];
        EXPECT_DOUBLE_EQ(tick["value"].get<double>(), -3.0 + 3.0 * i);
        EXPECT_EQ(tick["label"], i == 0 ? "\u22123" : i == 1 ? "0" : "3");
        const int row = tick["pixel"].get<int>();
        EXPECT_EQ(row, barTop + (2 - i) * length / 2);
        // Two rows inside the bar from the tick (the end ticks lie on the frame): the map's colour
        // at that row's value, to float rounding.
        const int inside = i == 0 ? row - 2 : row + 2;
        const double t = 1.0 - double(inside - barTop) / (length - 1);
        const glm::dvec3 expected(tf.sample(-3.0 + 6.0 * t));
        const glm::vec4 got = image.at(barLeft + barWidth / 2, inside);
        EXPECT_NEAR(got.r, expected.r, 1e-5) << "tick " << i;
        EXPECT_NEAR(got.g, expected.g, 1e-5) << "tick " << i;
        EXPECT_NEAR(got.b, expected.b, 1e-5) << "tick " << i;
        // The label: white ink within a line's height of the tick, right of the tick mark.
        float ink = 0.0f;
        for (int y = row - 8; y <= row + 8; ++y) {
            for (int x = barLeft + barWidth + 6; x < barLeft + barWidth + 40; ++x)
                ink += image.at(x, y).g * (image.at(x, y).r > 0.9f && image.at(x, y).b > 0.9f);
        }
        EXPECT_GT(ink, 5.0f) << "no label beside tick " << i;
    }

    const std::string referencePath = std::string(STRATA_TEST_REFERENCE_DIR) + "/legend.png";
    // Only STRATA_UPDATE_REFERENCES=1 (scripts/update_references.sh) rewrites the reference.
    if (const char* update = std::getenv("STRATA_UPDATE_REFERENCES");
        update && std::string(update) == "1") {
        writeImage(image, referencePath, ImageFormat::Png, "test");
    }
    const Image reference = readImage(referencePath, "test");
    ASSERT_EQ(reference.width, image.width);
    ASSERT_EQ(reference.height, image.height);
    // 8-bit sRGB steps. FreeType's anti-aliased coverage is deterministic for one FreeType
    // and font version (0 difference here); another version may hint a glyph edge differently,
    // hence up to 64 steps at a few edge pixels and a mean of at most 0.5 step.
    const auto toSrgb8 = [](float linear) {
        const float c = std::clamp(linear, 0.0f, 1.0f);
        const float s = c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
        return static_cast<int>(std::lround(s * 255.0f));
    };
    int maxDiff = 0;
    double sum = 0.0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            for (int c = 0; c < 3; ++c) {
                const int d = std::abs(toSrgb8(image.at(x, y)[c]) - toSrgb8(reference.at(x, y)[c]));
                maxDiff = std::max(maxDiff, d);
                sum += d;
            }
        }
    }
    EXPECT_LE(maxDiff, 64);
    EXPECT_LE(sum / (3.0 * image.width * image.height), 0.5);
}

// ---- VolumeWriter --------------------------------------------------------------------------

struct WriteCase {
    const char* name;
    const char* extension;
    VoxelFormat format;
    int components;
    bool oblique;
};

class VolumeWriterRoundTrip : public ::testing::TestWithParam<WriteCase> {};

// Written and read back: the same dimensions, origin, spacing, orientation and every sample
// (exactly: float32 through 9 significant digits in .dx, raw bytes in .vti and .nrrd). .dx
// reads back as float32 (exact for the uint8 values here).
TEST_P(VolumeWriterRoundTrip, ReadsBackExactly) {
    const WriteCase& c = GetParam();
    Volume v;
    v.dimensions = {5, 4, 3};
    v.components = c.components;
    v.format = c.format;
    v.spacing = {0.5, 0.75, 1.25};
    v.origin = {-12.5, 3.0, 7.125};
    if (c.oblique) {
        const double a = 0.3;
        v.orientation =
            glm::dmat3(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
    }
    v.fieldName = "potential";
    v.bytes.resize(v.voxelCount() * c.components * voxelFormatBytes(c.format));
    for (std::size_t i = 0; i < v.voxelCount() * c.components; ++i) {
        if (c.format == VoxelFormat::Float32) {
            const float f = static_cast<float>(std::sin(0.37 * double(i)) * 3.3e-3 * double(i + 1));
            std::memcpy(&v.bytes[i * 4], &f, 4);
        } else if (c.format == VoxelFormat::UInt8) {
            v.bytes[i] = static_cast<std::uint8_t>((i * 37) % 256);
        } else {
            const std::uint16_t u = static_cast<std::uint16_t>((i * 9973) % 65536);
            std::memcpy(&v.bytes[i * 2], &u, 2);
        }
    }
    v.updateStatistics();
    const auto dir = std::filesystem::temp_directory_path() / "strata_volume_writer_test";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / (std::string(c.name) + c.extension)).string();
    writeVolume(v, path, "test");
    const auto back = readVolume(path, "", "test");
    EXPECT_EQ(back->dimensions, v.dimensions);
    EXPECT_EQ(back->components, v.components);
    EXPECT_EQ(back->origin, v.origin);
    for (int axis = 0; axis < 3; ++axis) {
        EXPECT_NEAR(back->spacing[axis], v.spacing[axis], 1e-15);
        for (int row = 0; row < 3; ++row)
            EXPECT_NEAR(back->orientation[axis][row], v.orientation[axis][row], 1e-15);
    }
    if (std::string(c.extension) != ".dx") {
        EXPECT_EQ(back->format, v.format);
    }
    for (int z = 0; z < 3; ++z) {
        for (int y = 0; y < 4; ++y) {
            for (int x = 0; x < 5; ++x) {
                for (int k = 0; k < c.components; ++k)
                    ASSERT_EQ(back->value(x, y, z, k), v.value(x, y, z, k)) << x << y << z << k;
            }
        }
    }
    std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(
    Formats, VolumeWriterRoundTrip,
    ::testing::Values(WriteCase{"vti_float", ".vti", VoxelFormat::Float32, 1, true},
                      WriteCase{"vti_uint16_vector", ".vti", VoxelFormat::UInt16, 3, false},
                      WriteCase{"dx_float", ".dx", VoxelFormat::Float32, 1, false},
                      WriteCase{"dx_uint8_vector", ".dx", VoxelFormat::UInt8, 3, false},
                      WriteCase{"nrrd_float", ".nrrd", VoxelFormat::Float32, 1, true},
                      WriteCase{"nrrd_uint8_vector", ".nrrd", VoxelFormat::UInt8, 3, false}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(VolumeWriter, RefusesUnknownExtensions) {
    Volume v;
    v.dimensions = {1, 1, 1};
    v.bytes.resize(4);
    try {
        writeVolume(v, "/tmp/x.raw", "VolumeWriter 'w'");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "VolumeWriter 'w': cannot write '/tmp/x.raw': unsupported extension '.raw' "
                     "(supported: .vti, .dx, .nrrd)");
    }
}

}  // namespace
}  // namespace strata
