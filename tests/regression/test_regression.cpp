// Regression images, two kinds:
//  - cases/<name>/: a workspace.json of its own, the reference images its ImageWriters must
//    reproduce (reference/<writer id>.png) and a tolerance.json;
//  - shipped.json: every shipped workspace (workspaces/), rendered as shipped but at a small
//    size and at 1 and 4 samples per pixel, against shipped/<case>/<writer id>_s<samples>.png.
// The test renders through the real engine into a temporary folder and compares the PNGs'
// 8-bit channels (sRGB colour and alpha, one step = one grey level). Every non-zero tolerance
// carries a "reason". A failing comparison leaves the rendered image and a difference image
// next to it and says where.
//
// To (re)make the references after an intended change, and see what changed:
//   scripts/update_references.sh     (STRATA_UPDATE_REFERENCES=1 and a folder of before/after
//                                     and difference images)

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/json_format.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

// Only STRATA_UPDATE_REFERENCES=1 rewrites references: a variable left set to anything else
// (empty, 0) must not turn every check into a copy.
bool updating() {
    const char* value = std::getenv("STRATA_UPDATE_REFERENCES");
    return value && std::string(value) == "1";
}

Json readJson(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw Error(file.string() + ": missing");
    std::stringstream text;
    text << in.rdbuf();
    return parseJsonDocument(text.str(), file.string());
}

struct Tolerance {
    double max = 0;   // the largest difference of one channel, in 8-bit steps
    double mean = 0;  // the mean over every channel of every pixel
};

Tolerance toleranceOf(const Json& j, const std::string& where) {
    Tolerance t{j.at("max").get<double>(), j.at("mean").get<double>()};
    if ((t.max > 0 || t.mean > 0) &&
        !(j.contains("reason") && !j["reason"].get<std::string>().empty())) {
        throw Error(where + ": a non-zero tolerance needs a reason");
    }
    return t;
}

struct Difference {
    double max = 0, mean = 0;
    int worstX = 0, worstY = 0;
    std::vector<std::uint8_t> perPixel;  // the largest channel difference of each pixel
};

// The PNGs' own 8-bit RGBA: both go through the same decode and encode, so identical files
// differ by 0.
Difference compare(const Image& a, const Image& b) {
    const std::vector<std::uint8_t> pa = toSrgb8(a), pb = toSrgb8(b);
    Difference d;
    d.perPixel.assign(static_cast<std::size_t>(a.width) * a.height, 0);
    double sum = 0;
    for (std::size_t i = 0; i < pa.size(); ++i) {
        const int diff = std::abs(int(pa[i]) - int(pb[i]));
        sum += diff;
        std::uint8_t& pixel = d.perPixel[i / 4];
        pixel = std::max(pixel, static_cast<std::uint8_t>(diff));
        if (diff > d.max) {
            d.max = diff;
            d.worstX = static_cast<int>(i / 4 % a.width);
            d.worstY = static_cast<int>(i / 4 / a.width);
        }
    }
    d.mean = pa.empty() ? 0.0 : sum / double(pa.size());
    return d;
}

// Black where equal, brighter with the difference (one 8-bit step already shows as dark grey,
// 16 steps or more white).
Image differenceImage(const Difference& d, int width, int height) {
    Image image(width, height);
    for (std::size_t i = 0; i < d.perPixel.size(); ++i) {
        const float v = d.perPixel[i] == 0 ? 0.0f : std::min(1.0f, 0.1f + d.perPixel[i] / 16.0f);
        image.color[i] = glm::vec4(v, v, v, 1.0f);
    }
    return image;
}

// Checks one rendered PNG against its reference, or (updating) replaces the reference; with
// STRATA_REFERENCE_DIFFS set, an update that changes a reference leaves <name>.before.png,
// <name>.after.png and <name>.diff.png in that folder.
void check(const fs::path& rendered, const fs::path& reference, const Tolerance& tolerance,
           const std::string& name) {
    SCOPED_TRACE(name);
    ASSERT_TRUE(fs::exists(rendered)) << "the workspace wrote no " << rendered;
    if (updating()) {
        const char* diffs = std::getenv("STRATA_REFERENCE_DIFFS");
        if (diffs && *diffs && fs::exists(reference)) {
            const Image before = readImage(reference.string());
            const Image after = readImage(rendered.string());
            const bool sameSize = before.width == after.width && before.height == after.height;
            const Difference d = sameSize ? compare(after, before) : Difference{};
            if (!sameSize || d.max > 0) {
                const fs::path folder(diffs);
                fs::create_directories(folder);
                fs::copy_file(reference, folder / (name + ".before.png"),
                              fs::copy_options::overwrite_existing);
                fs::copy_file(rendered, folder / (name + ".after.png"),
                              fs::copy_options::overwrite_existing);
                if (sameSize) {
                    writeImage(differenceImage(d, after.width, after.height),
                               (folder / (name + ".diff.png")).string(), ImageFormat::Png);
                }
                std::cout << "changed: " << name << " (max " << d.max << ", mean " << d.mean
                          << ")\n";
            }
        }
        fs::create_directories(reference.parent_path());
        fs::copy_file(rendered, reference, fs::copy_options::overwrite_existing);
        return;
    }
    ASSERT_TRUE(fs::exists(reference))
        << "no reference " << reference << " (scripts/update_references.sh makes it)";
    const Image a = readImage(rendered.string());
    const Image b = readImage(reference.string());
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    const Difference d = compare(a, b);
    const bool ok = d.max <= tolerance.max && d.mean <= tolerance.mean;
    EXPECT_LE(d.max, tolerance.max) << "worst pixel " << d.worstX << "," << d.worstY;
    EXPECT_LE(d.mean, tolerance.mean);
    if (!ok) {
        const fs::path kept = fs::temp_directory_path() / "strata_regression_failures";
        fs::create_directories(kept);
        fs::copy_file(rendered, kept / (name + ".png"), fs::copy_options::overwrite_existing);
        writeImage(differenceImage(d, a.width, a.height), (kept / (name + ".diff.png")).string(),
                   ImageFormat::Png);
        ADD_FAILURE() << "the image and its difference from " << reference << " are in " << kept;
    }
}

std::vector<std::string> imageWriters(const Network& network) {
    std::vector<std::string> writers;
    for (const auto& p : network.processors()) {
        if (p->info().identifier == "ImageWriter")
            writers.push_back(p->identifier());
    }
    return writers;
}

fs::path freshFolder(const std::string& name) {
    const fs::path out = fs::temp_directory_path() / ("strata_regression_" + name);
    fs::remove_all(out);
    fs::create_directories(out);
    return out;
}

// ---- cases/ ----------------------------------------------------------------------------------

std::vector<std::string> caseNames() {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(STRATA_REGRESSION_DIR "/cases")) {
        if (fs::exists(entry.path() / "workspace.json"))
            names.push_back(entry.path().filename());
    }
    std::sort(names.begin(), names.end());
    return names;
}

class Regression : public ::testing::TestWithParam<std::string> {};

TEST_P(Regression, MatchesReference) {
    const fs::path dir = fs::path(STRATA_REGRESSION_DIR) / "cases" / GetParam();
    const Tolerance tolerance =
        toleranceOf(readJson(dir / "tolerance.json"), (dir / "tolerance.json").string());
    ProcessorFactory factory;
    registerHybridModule(factory);
    Network network;
    Workspace::load(network, factory, dir / "workspace.json");
    const fs::path out = freshFolder(GetParam());
    network.outputPlaces().setDirectory(out);
    const std::vector<std::string> writers = imageWriters(network);
    ASSERT_FALSE(writers.empty());
    network.compile().run();
    for (const auto& id : writers)
        check(out / (id + ".png"), dir / "reference" / (id + ".png"), tolerance, id);
    fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Cases, Regression, ::testing::ValuesIn(caseNames()),
                         [](const auto& row) { return row.param; });

// ---- The shipped workspaces ------------------------------------------------------------------

struct ShippedCase {
    std::string name;       // "heart_s4"
    std::string workspace;  // relative to workspaces/
    glm::ivec2 size{0};
    int samples = 1;
    Tolerance tolerance;
};

void PrintTo(const ShippedCase& c, std::ostream* os) {
    *os << c.name;
}

std::vector<ShippedCase> shippedCases() {
    const fs::path file = fs::path(STRATA_REGRESSION_DIR) / "shipped.json";
    const Json list = readJson(file);
    std::vector<ShippedCase> cases;
    for (const Json& c : list.at("cases")) {
        // 1 and 4 samples per pixel, unless the case names others (with its reason).
        const std::vector<int> counts =
            c.contains("samples") ? c["samples"].get<std::vector<int>>() : std::vector<int>{1, 4};
        if (c.contains("samples") && !c.contains("samplesReason"))
            throw Error(file.string() + ": " + c.at("workspace").dump() + " needs a samplesReason");
        for (int samples : counts) {
            ShippedCase s;
            s.workspace = c.at("workspace").get<std::string>();
            s.name = fs::path(s.workspace).stem().string() + "_s" + std::to_string(samples);
            s.size = {c.at("size")[0].get<int>(), c.at("size")[1].get<int>()};
            s.samples = samples;
            s.tolerance = toleranceOf(c.at("tolerance"), file.string() + ": " + s.workspace);
            cases.push_back(s);
        }
    }
    return cases;
}

// Loads a shipped workspace as shipped, at the case's size and samples (every collector), its
// images written as PNG: the comparison is in 8-bit steps, and an EXR writer's image is the
// same image in float.
void loadShipped(Network& network, const ProcessorFactory& factory, const ShippedCase& c) {
    Workspace::load(network, factory, fs::path(STRATA_SOURCE_DIR) / "workspaces" / c.workspace);
    for (const auto& p : network.processors()) {
        if (p->info().identifier == "FragmentCollector") {
            p->property("size")->setJson(Json::array({c.size.x, c.size.y}), "size");
            p->property("samples")->setJson(c.samples, "samples");
        }
        if (p->info().identifier == "ImageWriter")
            p->property("format")->setJson("png", "format");
    }
}

fs::path shippedReference(const ShippedCase& c, const std::string& writer) {
    return fs::path(STRATA_REGRESSION_DIR) / "shipped" / fs::path(c.workspace).stem() /
           (writer + "_s" + std::to_string(c.samples) + ".png");
}

class Shipped : public ::testing::TestWithParam<ShippedCase> {};

TEST_P(Shipped, MatchesReference) {
    const ShippedCase& c = GetParam();
    ProcessorFactory factory;
    registerHybridModule(factory);
    Network network;
    loadShipped(network, factory, c);
    const fs::path out = freshFolder(c.name);
    network.outputPlaces().setDirectory(out);
    const std::vector<std::string> writers = imageWriters(network);
    ASSERT_FALSE(writers.empty());
    network.compile().run();
    for (const auto& id : writers)
        check(out / (id + ".png"), shippedReference(c, id), c.tolerance, c.name + "_" + id);
    fs::remove_all(out);
}

INSTANTIATE_TEST_SUITE_P(Workspaces, Shipped, ::testing::ValuesIn(shippedCases()),
                         [](const auto& row) { return row.param.name; });

// A test of the tests: a change a user would see in a shipped scene (the heart's vessel 0.05
// more opaque, the protein's potential in another colour map) fails its comparison. Were the
// tolerances so loose that it passed, the references would prove nothing.
TEST(ShippedReferences, SeeAOneValueChange) {
    if (updating())
        GTEST_SKIP() << "the references are being remade";
    ProcessorFactory factory;
    registerHybridModule(factory);
    const struct {
        const char* workspace;
        const char* property;
        Json value;
        const char* writer;
    } changes[] = {
        {"heart.json", "vesselLook.opacity", 0.45, "heart"},
        {"protein.json", "potentialLook.transferFunction",
         Json::parse(R"({"preset": "viridis", "range": [-3.0, 3.0], "alpha": [[-3.0, 0.15],
             [-1.2, 0.04], [-0.6, 0.0], [0.6, 0.0], [1.2, 0.04], [3.0, 0.15]]})"),
         "protein_image"},
    };
    for (const auto& change : changes) {
        SCOPED_TRACE(change.property);
        ShippedCase c;
        for (const ShippedCase& s : shippedCases()) {
            if (s.workspace == change.workspace && s.samples == 1)
                c = s;
        }
        ASSERT_FALSE(c.name.empty());
        Network network;
        loadShipped(network, factory, c);
        network.property(change.property).setJson(change.value, change.property);
        const fs::path out = freshFolder("changed_" + c.name);
        network.outputPlaces().setDirectory(out);
        network.compile().run();
        const Image changed = readImage((out / (std::string(change.writer) + ".png")).string());
        const Image reference = readImage(shippedReference(c, change.writer).string());
        ASSERT_EQ(changed.width, reference.width);
        const Difference d = compare(changed, reference);
        EXPECT_TRUE(d.max > c.tolerance.max || d.mean > c.tolerance.mean)
            << "max " << d.max << ", mean " << d.mean << " pass the tolerance";
        std::cout << change.property << " changed: max " << d.max << ", mean " << d.mean << "\n";
        fs::remove_all(out);
    }
}

}  // namespace
}  // namespace strata
