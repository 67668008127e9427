// `strata run` on real scenes under hostile conditions (issue 17): a full disk during the image
// write, and a long orbit whose resident memory must stay flat.

#include <gtest/gtest.h>

#include "cli_support.h"

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>

#include "core/json_format.h"
#include "io/image_io.h"

namespace {

namespace fs = std::filesystem;

using Result = strata::test::CliResult;
using strata::test::runStrata;

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

class CliRenderTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("strata_cli_render_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_ / "out");
    }
    void TearDown() override {
        ::umount((dir_ / "out").c_str());
        fs::remove_all(dir_);
    }
    std::string workspace(const std::string& name) const {
        return std::string(STRATA_SOURCE_DIR) + "/workspaces/" + name;
    }
    fs::path dir_;
};

TEST_F(CliRenderTest, FullDiskFailsTheRunAndKeepsThePreviousImage) {
    if (::geteuid() != 0)
        GTEST_SKIP() << "mounting a small tmpfs needs root";
    const fs::path out = dir_ / "out";
    if (::mount("tmpfs", out.c_str(), "tmpfs", 0, "size=32k") != 0) {
        GTEST_SKIP() << "cannot mount a tmpfs here: " << std::strerror(errno);
    }
    const fs::path image = out / "mesh_opaque.exr";
    std::ofstream(image) << "the previous image";
    // 600 x 400 pixels of float RGBA and depth are far more than 32 KB, even compressed.
    const Result r =
        runStrata("run " + workspace("examples/mesh_opaque.json") +
                  " --size 600x400 --set mesh_opaque.format=exr --output " + out.string());
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("cannot write '" + image.string() + "': No space left on device"),
              std::string::npos)
        << r.output;
    EXPECT_TRUE(readFile(image) == "the previous image") << "the previous image was replaced";
    for (const auto& entry : fs::directory_iterator(out)) {
        EXPECT_EQ(entry.path(), image) << "left behind: " << entry.path();
    }
}

// Forcing bricks on a shipped workspace: the heart's LIC volume (5.2 MB of texture) in two and
// in four bricks. A split volume's bricks share its events, so no face splits a step and the
// image is the unsplit one up to float rounding of the bricks' texture coordinates: measured
// 2.5e-6 (two bricks) and 4.2e-6 (four). The bound is 2e-5.
TEST_F(CliRenderTest, BricksLeaveTheHeartAsItWas) {
    const auto render = [&](const std::string& budget) {
        const fs::path out = dir_ / ("bricks" + budget);
        const Result r = runStrata("run " + workspace("heart.json") +
                                   " --size 160x120 --set heart.format=exr --set "
                                   "compose.brickMegabytes=" +
                                   budget + " --output " + out.string() + " --stats " +
                                   (out / "stats.json").string());
        EXPECT_EQ(r.exitCode, 0) << r.output;
        const strata::Json stats = strata::Json::parse(readFile(out / "stats.json"));
        std::size_t bricks = 0;
        for (const auto& p : stats["run"]["ran"]) {
            if (p.contains("statistics") && p["statistics"].contains("volumeBricks"))
                bricks = p["statistics"]["volumeBricks"].get<std::size_t>();
        }
        return std::make_pair(strata::readImage((out / "heart.exr").string()), bricks);
    };
    const auto [whole, one] = render("2048");
    EXPECT_EQ(one, 1u);
    for (const auto& [budget, count] :
         std::vector<std::pair<std::string, std::size_t>>{{"3", 2}, {"1.5", 4}}) {
        const auto [bricked, bricks] = render(budget);
        EXPECT_EQ(bricks, count) << budget;
        ASSERT_EQ(bricked.color.size(), whole.color.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < whole.color.size(); ++i) {
            for (int k = 0; k < 4; ++k) {
                worst = std::max(worst,
                                 std::abs(double(whole.color[i][k]) - double(bricked.color[i][k])));
            }
        }
        EXPECT_LT(worst, 2e-5) << budget << " MiB";
    }
}

// Tiles on shipped workspaces (docs/abuffer.md#tiles). Where the frame's targets fit the tile
// budget, every tile captures into the whole frame's pre-pass with a scissor and is resolved
// with the frame's rays, so the tiled image is the untiled one bit for bit in float: the heart
// (LIC volume, translucent vessel) and the protein supersampled (samples 4: tiles hold whole
// pixels, each downsampled into its place), with tiles that do not divide the frame.
namespace {

struct TileRender {
    strata::Image image;
    strata::Json compose, collect;
};

}  // namespace

TEST_F(CliRenderTest, TilesEqualTheUntiledFrameBitForBit) {
    const auto render = [&](const std::string& name, const std::string& args,
                            const std::string& writer, const std::string& environment = "") {
        const fs::path out = dir_ / ("tiles" + std::to_string(std::hash<std::string>()(args)));
        const Result r = runStrata("run " + workspace(name + ".json") + " " + args + " --set " +
                                       writer + ".format=exr --output " + out.string() +
                                       " --stats " + (out / "stats.json").string(),
                                   environment);
        EXPECT_EQ(r.exitCode, 0) << r.output;
        TileRender result;
        const strata::Json stats = strata::Json::parse(readFile(out / "stats.json"));
        for (const auto& p : stats["run"]["ran"]) {
            if (p["id"] == "compose")
                result.compose = p["statistics"];
            if (p["id"] == "collect")
                result.collect = p["statistics"];
        }
        result.image = strata::readImage((out / (writer + ".exr")).string());
        return result;
    };
    struct Case {
        std::string workspace, args, writer;
        std::size_t tiles;
    };
    for (const Case& c :
         {Case{"heart", "--size 160x120", "heart", 25},
          Case{"protein", "--size 96x72 --set collect.samples=4", "protein_image", 9}}) {
        const TileRender whole = render(c.workspace, c.args, c.writer);
        EXPECT_FALSE(whole.compose.contains("tiles")) << c.workspace;
        const TileRender tiled =
            render(c.workspace, c.args + " --set 'collect.tileSize=[37,29]'", c.writer);
        EXPECT_EQ(tiled.compose.value("tiles", 0u), c.tiles) << c.workspace;
        EXPECT_EQ(tiled.collect.value("exactTiles", false), true) << c.workspace;
        EXPECT_EQ(tiled.compose["fragments"], whole.compose["fragments"]) << c.workspace;
        EXPECT_EQ(tiled.collect["fragments"], whole.collect["fragments"]) << c.workspace;
        ASSERT_EQ(tiled.image.color.size(), whole.image.color.size()) << c.workspace;
        EXPECT_TRUE(tiled.image.color == whole.image.color) << c.workspace;
        EXPECT_TRUE(tiled.image.depth == whole.image.depth) << c.workspace;

        // A budget too small for the frame's targets: every tile has its own, drawn with the
        // frame's viewport moved by its origin. The rasterizer then rounds differently (its
        // window coordinates and plane equations are anchored at the window's origin): fragment
        // depths and colours move in their last bits, a few ray steps split elsewhere, and a
        // sub-sample on a triangle's edge may change sides. Measured: the heart 0 pixels off by
        // more than 1/255 (at most 4.0e-4), the protein 5 of 6912 (at most 0.046, a quarter of
        // an edge's contrast). The bound: at most 0.2 % of pixels off by more than 1/255.
        const TileRender own = render(c.workspace, c.args, c.writer, "STRATA_TILE_BUDGET=200K");
        EXPECT_GT(own.compose.value("tiles", 0u), 1u) << c.workspace;
        EXPECT_EQ(own.collect.value("exactTiles", true), false) << c.workspace;
        ASSERT_EQ(own.image.color.size(), whole.image.color.size()) << c.workspace;
        std::size_t off = 0;
        for (std::size_t i = 0; i < whole.image.color.size(); ++i) {
            double worst = 0.0;
            for (int k = 0; k < 4; ++k) {
                worst = std::max(worst, std::abs(double(whole.image.color[i][k]) -
                                                 double(own.image.color[i][k])));
            }
            off += worst > 1.0 / 255.0 ? 1 : 0;
        }
        EXPECT_LE(double(off), 0.002 * double(whole.image.color.size())) << c.workspace;
    }
}

// A capture that runs out of room falls back to tiles: STRATA_STORAGE_BLOCK=256K stands in for a
// small GPU, and fragmentsPerPixel 0.01 makes the plan expect the heart's frame to fit. Its
// paged list then gives up after growing to the block (ABufferFull), the frame is rendered again
// as four tiles (the collector's tileSplits), a tile that still does not fit is split by the
// compositor, and the image is the one of a GPU with room, bit for bit (the tiles share the
// frame's targets). A bad value is named.
TEST_F(CliRenderTest, ACaptureWithoutRoomFallsBackToTiles) {
    const auto render = [&](const std::string& name, const std::string& environment) {
        const fs::path out = dir_ / name;
        const Result r = runStrata("run " + workspace("heart.json") +
                                       " --size 160x120 --set heart.format=exr --set "
                                       "collect.fragmentsPerPixel=0.01 --output " +
                                       out.string() + " --stats " + (out / "stats.json").string(),
                                   environment);
        EXPECT_EQ(r.exitCode, 0) << r.output;
        strata::Json collect, compose;
        const strata::Json stats = strata::Json::parse(readFile(out / "stats.json"));
        for (const auto& p : stats["run"]["ran"]) {
            if (p["id"] == "collect")
                collect = p["statistics"];
            if (p["id"] == "compose")
                compose = p["statistics"];
        }
        return std::make_tuple(strata::readImage((out / "heart.exr").string()), collect, compose);
    };
    const auto [roomy, roomyCollect, roomyCompose] = render("roomy", "");
    EXPECT_FALSE(roomyCollect.contains("tiles"));
    const auto [tight, tightCollect, tightCompose] = render("tight", "STRATA_STORAGE_BLOCK=256K");
    EXPECT_EQ(tightCollect.value("tileSplits", 0), 1);
    EXPECT_GE(tightCompose.value("tiles", 0), 4);
    EXPECT_EQ(tightCollect.value("exactTiles", false), true);
    EXPECT_EQ(tightCollect["fragments"], roomyCollect["fragments"]);
    EXPECT_TRUE(tight.color == roomy.color);
    EXPECT_TRUE(tight.depth == roomy.depth);

    const Result bad = runStrata(
        "run " + workspace("heart.json") + " --size 16x12 --output " + (dir_ / "bad").string(),
        "STRATA_STORAGE_BLOCK=lots");
    EXPECT_EQ(bad.exitCode, 1) << bad.output;
    EXPECT_NE(bad.output.find("A-buffer: STRATA_STORAGE_BLOCK 'lots' is not a byte count"),
              std::string::npos)
        << bad.output;
}

TEST_F(CliRenderTest, LongOrbitKeepsMemoryFlat) {
#if defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "resident memory under AddressSanitizer (quarantine, shadow memory) says "
                    "nothing about Strata's";
#endif
    // 40 frames of the heart (volume LIC, translucent vessel). While the compositor and the
    // collector made their GPU targets anew each frame, resident memory grew with the frame
    // count (measured at this size: 36 MB from frame 5 to 40 with both, 22 MB with the
    // collector's alone); kept targets measured 0.4 MB. The margin is the allocator's and the
    // driver's noise, well below either growth.
    const int frames = 40;
    const fs::path stats = dir_ / "stats.json";
    const Result r = runStrata("run " + workspace("heart.json") + " --size 320x240 --orbit " +
                               std::to_string(frames) + " --output " + (dir_ / "out").string() +
                               " --stats " + stats.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    const strata::Json j = strata::Json::parse(readFile(stats));
    ASSERT_EQ(j["frames"].size(), static_cast<std::size_t>(frames));
    const double fifth = j["frames"][4]["residentBytes"].get<double>();
    const double last = j["frames"][frames - 1]["residentBytes"].get<double>();
    ASSERT_GT(fifth, 0.0);
    const double marginBytes = 8.0 * 1024 * 1024;
    EXPECT_LE(last, fifth + marginBytes)
        << "resident memory after frame 5: " << fifth / 1048576 << " MB, after frame " << frames
        << ": " << last / 1048576 << " MB";
}

}  // namespace
