// Images a scientist would publish (issue 14): colour map presets, the camera fit and the
// warning when nothing is in view, the colour legend with FreeType text (pixels against a
// reference), and VolumeWriter -> readVolume round trips.

#include <gtest/gtest.h>

#include <tuple>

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

// A black CPU image of a given size, from code: an ImageOutport through a small processor.
struct Black : Processor {
    Black(std::string id, glm::ivec2 imageSize)
        : Processor(std::move(id)), size(imageSize), out("image") {
        addPort(out);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo i{"Black", "Black", "Test", "A black image"};
        return i;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        auto image = std::make_shared<Image>(size.x, size.y);
        for (auto& c : image->color)
            c = glm::vec4(0, 0, 0, 1);
        out.setData(image);
    }
    glm::ivec2 size;
    ImageOutport out;
};

// A legend on a black image against a reference image (tests/gl/reference/legend.png), and
// independently: the bar's colour at each tick equals the map's colour at the tick's value, the
// statistics list the ticks, and each label has ink beside its tick.
// With sizing image (the default) the legend keeps its share of the image: fontSize and
// barWidth are pixels of an image whose smaller side is 600, so the box grows with the image
// (the text's metrics round to whole pixels, so by the ratio within 5 %) and stays 14-pixel
// text at 800 x 600; with sizing pixels its text, bar and width are the same at every size (the
// bar's length is a fraction of the image either way).
TEST(ColorLegendRender, SizedRelativeToTheImageOrInPixels) {
    const auto box = [](glm::ivec2 size, const char* sizing) {
        Network network;
        network.emplace<test::ImageCapture>("capture");
        auto& legend = network.emplace<ColorLegend>("legend");
        network.add(std::make_unique<Black>("black", size));
        network.connect("black.image", "legend.input");
        network.connect("legend.image", "capture.image");
        legend.property("title")->setJson("Speed", "test");
        legend.property("sizing")->setJson(sizing, "test");
        network.compile().run();
        const Json stats = legend.statistics();
        return std::make_tuple(stats["box"][2].get<int>(), stats["box"][3].get<int>(),
                               stats["fontSize"].get<int>(), stats["bar"][2].get<int>());
    };
    const auto [w600, h600, font600, bar600] = box({800, 600}, "image");
    EXPECT_EQ(font600, 14);
    EXPECT_EQ(bar600, 14);
    EXPECT_EQ(std::make_tuple(w600, h600, font600, bar600), box({800, 600}, "pixels"));
    const auto [w1800, h1800, font1800, bar1800] = box({2400, 1800}, "image");
    EXPECT_EQ(font1800, 42);
    EXPECT_EQ(bar1800, 42);
    EXPECT_NEAR(double(w1800) / w600, 3.0, 0.15);
    EXPECT_NEAR(double(h1800) / h600, 3.0, 0.15);
    const auto [w300, h300, font300, bar300] = box({400, 300}, "image");
    EXPECT_EQ(font300, 7);
    EXPECT_EQ(bar300, 7);
    EXPECT_NEAR(double(w300) / w600, 0.5, 0.05);
    EXPECT_NEAR(double(h300) / h600, 0.5, 0.05);
    const auto [wPixels, hPixels, fontPixels, barPixels] = box({2400, 1800}, "pixels");
    EXPECT_EQ(std::make_tuple(wPixels, fontPixels, barPixels), std::make_tuple(w600, 14, 14));
    EXPECT_GT(hPixels, h600);
}

TEST(ColorLegendRender, MatchesTheReferenceAndTheMap) {
    Network network;
    auto& capture = network.emplace<test::ImageCapture>("capture");
    auto& legend = network.emplace<ColorLegend>("legend");
    network.add(std::make_unique<Black>("black", glm::ivec2(160, 120)));
    network.connect("black.image", "legend.input");
    network.connect("legend.image", "capture.image");
    legend.property("colorMap")
        ->setJson(Json::parse(R"({"preset": "electrostatics", "range": [-3, 3]})"), "test");
    legend.property("title")->setJson("Potential", "test");
    legend.property("units")->setJson("kT/e", "test");
    legend.property("ticks")->setJson(3, "test");
    legend.property("position")->setJson("topLeft", "test");
    legend.property("length")->setJson(0.6, "test");
    legend.property("sizing")->setJson("pixels", "test");  // the reference's 14-pixel text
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

// A fragment list that carries only a camera: all the triad reads from the camera inport.
struct CameraOnly : Processor {
    CameraOnly(std::string id, Camera shown)
        : Processor(std::move(id)), camera(shown), out("fragments") {
        addPort(out);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo i{"CameraOnly", "Camera only", "Test", "A camera"};
        return i;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        auto list = std::make_shared<FragmentList>();
        list->camera = camera;
        list->dataBounds = data;
        out.setData(list);
    }
    Camera camera;
    Bounds data;  // none: the legend has nothing to keep off
    FragmentListOutport out;
};

// Keeping off the data: an orthographic camera down -z, 4 units high, on a 200 x 200 image shows
// x and y in [-2, 2]. The bar (topRight) and the triad (bottomLeft) move to the first corner
// their box misses the data's outline in, the triad keeping off the bar too, and stay where they
// were asked to be when the data covers every corner or avoidData is off.
TEST(ColorLegendPlacement, KeepsOffTheDataWhereACornerLeavesRoom) {
    struct Case {
        const char* what;
        glm::dvec2 x;  // the data's extent along x (y spans the view)
        bool avoid;
        const char* bar;
        const char* triad;
    };
    const Case cases[] = {{"data on the right", {0.0, 2.0}, true, "topLeft", "bottomLeft"},
                          {"data on the left", {-2.0, 0.0}, true, "topRight", "bottomRight"},
                          {"data everywhere", {-2.0, 2.0}, true, "topRight", "bottomLeft"},
                          {"avoidData off", {0.0, 2.0}, false, "topRight", "bottomLeft"}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        Camera camera;
        camera.projection = Camera::Projection::Orthographic;
        camera.from = {0.0, 0.0, 5.0};
        camera.height = 4.0;
        Network network;
        network.add(std::make_unique<Black>("black", glm::ivec2(200, 200)));
        auto shown = std::make_unique<CameraOnly>("camera", camera);
        shown->data.extend(glm::dvec3(c.x.x, -1.9, -1.0));
        shown->data.extend(glm::dvec3(c.x.y, 1.9, 1.0));
        network.add(std::move(shown));
        auto& legend = network.emplace<ColorLegend>("legend");
        auto& capture = network.emplace<test::ImageCapture>("capture");
        network.connect("black.image", "legend.input");
        network.connect("camera.fragments", "legend.camera");
        network.connect("legend.image", "capture.image");
        legend.property("triad")->setJson(true, "test");
        legend.property("sizing")->setJson("pixels", "test");
        legend.property("avoidData")->setJson(c.avoid, "test");
        network.compile().run();
        const Json stats = legend.statistics();
        EXPECT_EQ(stats["position"], c.bar);
        EXPECT_EQ(stats["triad"]["position"], c.triad);
        // The bar's box lies where its corner says, inside the image.
        const Json box = stats["box"];
        const bool left = std::string(c.bar) == "topLeft";
        EXPECT_EQ(box[0].get<int>() < 100, left);
        EXPECT_LT(box[1].get<int>(), 100);
        // The bar was drawn where its box says: the box holds ink, the opposite side none.
        std::size_t inside = 0, across = 0;
        const int bx = box[0].get<int>(), by = box[1].get<int>();
        const int bw = box[2].get<int>(), bh = box[3].get<int>();
        for (int y = by; y < by + bh; ++y) {
            for (int x = bx; x < bx + bw; ++x) {
                inside += capture.image->at(x, y).r > 0.0f ? 1 : 0;
                across += capture.image->at(199 - x, y).r > 0.0f ? 1 : 0;
            }
        }
        EXPECT_GT(inside, 100u);
        EXPECT_EQ(across, 0u);
    }
}

// The orientation triad against its geometry: each arm is the world axis as the camera sees it,
// (r . e, -u . e) in pixels (y down) for the camera's right r and up u, from the camera's own
// definition rather than its view matrix; the arms are drawn back to front (the axis pointing
// most at the viewer last); and every pixel of the triad outside the axis labels is the image
// that definition gives, the arms drawn as lines of the stated width with coverage falling
// from 1 to 0 over the pixel from half the width (the legend's anti-aliasing), to float
// rounding. Three cameras: straight down -z (z points at the viewer and has no arm), oblique
// from above, and from below.
TEST(ColorLegendTriad, ArmsAreTheWorldAxesAsTheCameraSeesThem) {
    struct Case {
        const char* what;
        glm::dvec3 from, up;
    };
    const Case cases[] = {{"down -z", {0.0, 0.0, 5.0}, {0.0, 1.0, 0.0}},
                          {"oblique", {3.0, -4.0, 2.5}, {0.0, 0.0, 1.0}},
                          {"from below", {-2.0, 1.5, -4.0}, {0.0, 1.0, 0.0}}};
    const glm::dvec3 colors[3] = {{0.9, 0.15, 0.1}, {0.2, 0.8, 0.2}, {0.25, 0.4, 1.0}};
    const char* names[3] = {"x", "y", "z"};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.what);
        Camera camera;
        camera.from = c.from;
        camera.to = glm::dvec3(0.0);
        camera.up = c.up;
        Network network;
        network.add(std::make_unique<Black>("black", glm::ivec2(320, 240)));
        network.add(std::make_unique<CameraOnly>("camera", camera));
        auto& legend = network.emplace<ColorLegend>("legend");
        auto& capture = network.emplace<test::ImageCapture>("capture");
        network.connect("black.image", "legend.input");
        network.connect("camera.fragments", "legend.camera");
        network.connect("legend.image", "capture.image");
        legend.property("triad")->setJson(true, "test");
        legend.property("fontSize")->setJson(30, "test");
        legend.property("sizing")->setJson("pixels", "test");
        network.compile().run();
        const Image& image = *capture.image;
        const Json triad = legend.statistics()["triad"];
        const glm::dvec2 centre(triad["centre"][0].get<double>(), triad["centre"][1].get<double>());
        const double arm = triad["arm"].get<double>();
        const double width = triad["lineWidth"].get<double>();
        EXPECT_GE(arm, 20.0);
        // Bottom left, clear of the edges by a label's room.
        EXPECT_LT(centre.x - arm - 30, 40.0);
        EXPECT_GT(centre.y + arm + 30, 200.0);
        EXPECT_GT(centre.x - arm - 30, 0.0);
        EXPECT_LT(centre.y + arm + 30, 240.0);

        const glm::dvec3 f = glm::normalize(camera.to - camera.from);
        const glm::dvec3 r = glm::normalize(glm::cross(f, camera.up));
        const glm::dvec3 u = glm::cross(r, f);
        glm::dvec2 tips[3];
        double towards[3];
        for (int a = 0; a < 3; ++a) {
            const glm::dvec3 e(a == 0, a == 1, a == 2);
            tips[a] = centre + arm * glm::dvec2(glm::dot(e, r), -glm::dot(e, u));
            towards[a] = -glm::dot(e, f);
        }
        int order[3] = {0, 1, 2};
        std::sort(order, order + 3, [&](int a, int b) { return towards[a] < towards[b]; });
        ASSERT_EQ(triad["axes"].size(), 3u);
        std::vector<glm::ivec4> labels;
        for (int i = 0; i < 3; ++i) {
            const Json& axis = triad["axes"][std::size_t(i)];
            const int a = order[i];
            EXPECT_EQ(axis["axis"], names[a]) << "drawn " << i << "th";
            EXPECT_NEAR(axis["tip"][0].get<double>(), tips[a].x, 1e-9) << names[a];
            EXPECT_NEAR(axis["tip"][1].get<double>(), tips[a].y, 1e-9) << names[a];
            EXPECT_NEAR(axis["towardsViewer"].get<double>(), towards[a], 1e-9) << names[a];
            const Json& l = axis["label"];
            labels.push_back({l[0].get<int>(), l[1].get<int>(), l[2].get<int>(), l[3].get<int>()});
            // The label lies beyond its arm's tip, along the arm.
            const glm::dvec2 labelCentre(labels.back().x + 0.5 * labels.back().z,
                                         labels.back().y + 0.5 * labels.back().w);
            EXPECT_GT(glm::length(labelCentre - centre), glm::length(tips[a] - centre) - 1.0);
        }

        // The expected image: black, then the arms back to front.
        int compared = 0;
        int inked[3] = {0, 0, 0};
        const int reach = static_cast<int>(std::ceil(arm + width));
        for (int y = int(centre.y) - reach; y <= int(centre.y) + reach; ++y) {
            for (int x = int(centre.x) - reach; x <= int(centre.x) + reach; ++x) {
                bool inLabel = false;
                for (const glm::ivec4& l : labels)
                    inLabel = inLabel || (x >= l.x && x < l.x + l.z && y >= l.y && y < l.y + l.w);
                if (inLabel)
                    continue;
                const glm::dvec2 p(x + 0.5, y + 0.5);
                glm::dvec3 expected(0.0);
                for (const int a : order) {
                    const glm::dvec2 ab = tips[a] - centre;
                    const double t = std::clamp(
                        glm::dot(p - centre, ab) / std::max(glm::dot(ab, ab), 1e-12), 0.0, 1.0);
                    const double d = glm::length(p - (centre + t * ab));
                    const double cover = std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0);
                    expected = colors[a] * cover + expected * (1.0 - cover);
                    inked[a] += cover >= 1.0 ? 1 : 0;
                }
                const glm::vec4 got = image.at(x, y);
                for (int k = 0; k < 3; ++k)
                    ASSERT_NEAR(got[k], expected[k], 1e-5) << "pixel " << x << "," << y;
                ++compared;
            }
        }
        EXPECT_GT(compared, 2000);
        // Every arm the camera sees sideways was compared solid along most of its length (its
        // label's bitmap may cover the last few pixels before the tip; measured 24 of 30).
        for (int a = 0; a < 3; ++a) {
            const double length = glm::length(tips[a] - centre);
            if (length > 5.0) {
                EXPECT_GE(inked[a], int(0.7 * length)) << names[a];
            }
        }
    }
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
