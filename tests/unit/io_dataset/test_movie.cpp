// strata run --movie: an H.264 MP4 from an orbit whose frame count and size ffprobe confirms,
// the PNG frames removed unless --keep-frames, and a failing encoder that leaves no file.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "io/image_io.h"
#include "io_test_support.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

struct Result {
    int status = -1;
    std::string output;  // stdout and stderr
};

Result shell(const std::string& command) {
    Result r;
    FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
    if (!pipe)
        return r;
    std::array<char, 4096> buffer{};
    std::size_t n = 0;
    while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
        r.output.append(buffer.data(), n);
    const int status = ::pclose(pipe);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

bool haveFfmpeg() {
    return shell("command -v ffmpeg && command -v ffprobe").status == 0;
}

// strata run on the opaque carotid mesh at 64 x 48 (even) or 65 x 49 (odd, padded).
Result renderMovie(const test::TempDir& dir, const std::string& extra,
                   const std::string& env = "") {
    return shell(env +
                 " '" STRATA_EXECUTABLE "' run '" STRATA_SOURCE_DIR
                 "/workspaces/examples/mesh_opaque.json' --output '" +
                 dir.file("out") + "' --orbit 4 " + extra);
}

TEST(Movie, FfprobeConfirmsFramesAndSize) {
    if (!haveFfmpeg())
        GTEST_SKIP() << "ffmpeg is not installed (scripts/setup.sh installs it)";
    test::TempDir dir;
    const std::string movie = dir.file("orbit.mp4");
    const Result r = renderMovie(dir, "--size 64x48 --fps 12 --quality 30 --movie '" + movie + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("encoding " + movie + ": 4 frames at 12 frames/s"), std::string::npos)
        << r.output;
    const Result probe = shell(
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=codec_name,width,height,nb_read_frames,r_frame_rate -of "
        "csv=p=0 '" +
        movie + "'");
    ASSERT_EQ(probe.status, 0) << probe.output;
    EXPECT_EQ(probe.output, "h264,64,48,12/1,4\n");
    // The frames were only the movie's material.
    EXPECT_TRUE(fs::is_empty(dir.file("out"))) << r.output;
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().filename().string().rfind(".strata-", 0), std::string::npos)
            << entry.path();
}

TEST(Movie, KeepFramesAndOddSizes) {
    if (!haveFfmpeg())
        GTEST_SKIP() << "ffmpeg is not installed (scripts/setup.sh installs it)";
    test::TempDir dir;
    const std::string movie = dir.file("odd.mp4");
    const Result r = renderMovie(dir, "--size 65x49 --keep-frames --movie '" + movie + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    for (int i = 0; i < 4; ++i)
        EXPECT_TRUE(fs::exists(dir.file("out/mesh_opaque_000" + std::to_string(i) + ".png")));
    // yuv420p needs even sizes: padded by one pixel.
    const Result probe = shell(
        "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
        "stream=width,height,nb_read_frames -of csv=p=0 '" +
        movie + "'");
    EXPECT_EQ(probe.output, "66,50,4\n");
}

// The movie holds the rendered frames, in order: each frame ffmpeg decodes is close to the PNG
// frame of its place (H.264 at --quality 0 is lossless in YUV, so what remains is the 4:2:0
// chroma of the RGB-to-YUV conversion) and further from every other frame, which no bound
// on the difference could show.
TEST(Movie, DecodedFramesAreTheRenderedFramesInOrder) {
    if (!haveFfmpeg())
        GTEST_SKIP() << "ffmpeg is not installed (scripts/setup.sh installs it)";
    test::TempDir dir;
    const std::string movie = dir.file("orbit.mp4");
    const Result r =
        renderMovie(dir, "--size 64x48 --quality 0 --keep-frames --movie '" + movie + "'");
    ASSERT_EQ(r.status, 0) << r.output;
    fs::create_directories(dir.file("decoded"));
    const Result decode = shell("ffmpeg -v error -i '" + movie + "' -vsync 0 '" +
                                dir.file("decoded") + "/frame_%04d.png'");
    ASSERT_EQ(decode.status, 0) << decode.output;
    std::vector<std::vector<std::uint8_t>> rendered, decoded;
    for (int i = 0; i < 4; ++i) {
        rendered.push_back(
            toSrgb8(readImage(dir.file("out/mesh_opaque_000" + std::to_string(i) + ".png"))));
        decoded.push_back(
            toSrgb8(readImage(dir.file("decoded/frame_000" + std::to_string(i + 1) + ".png"))));
    }
    ASSERT_FALSE(fs::exists(dir.file("decoded/frame_0005.png"))) << "more frames than rendered";
    const auto meanDifference = [](const std::vector<std::uint8_t>& a,
                                   const std::vector<std::uint8_t>& b) {
        double sum = 0;
        for (std::size_t k = 0; k < a.size(); ++k) {
            if (k % 4 != 3)  // colour: the movie has no alpha
                sum += std::abs(int(a[k]) - int(b[k]));
        }
        return sum / (double(a.size()) * 3.0 / 4.0);
    };
    for (int i = 0; i < 4; ++i) {
        ASSERT_EQ(decoded[i].size(), rendered[i].size());
        const double own = meanDifference(decoded[i], rendered[i]);
        std::printf("frame %d: mean difference %.3f of 255\n", i, own);
        // Measured 1.7 to 2.5 at 64 x 48: 4:2:0 chroma on a small image of many edges.
        EXPECT_LT(own, 4.0) << "frame " << i;
        for (int j = 0; j < 4; ++j) {
            if (j != i) {
                EXPECT_LT(own, meanDifference(decoded[i], rendered[j])) << i << " vs " << j;
            }
        }
    }
}

TEST(Movie, FailingEncoderLeavesNoFile) {
    test::TempDir dir;
    const std::string movie = dir.file("broken.mp4");
    test::writeText(movie, "the previous movie");
    const std::string fake = dir.file("fake-ffmpeg");
    test::writeText(fake, "#!/bin/sh\necho 'Unknown encoder libx264' >&2\nexit 1\n");
    fs::permissions(fake, fs::perms::owner_all);
    const Result r =
        renderMovie(dir, "--size 64x48 --movie '" + movie + "'", "STRATA_FFMPEG='" + fake + "'");
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("strata: error: --movie '" + movie +
                            "': ffmpeg failed (exit status 1): Unknown encoder libx264\n"),
              std::string::npos)
        << r.output;
    std::ifstream in(movie);
    std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(kept, "the previous movie");
    EXPECT_TRUE(fs::is_empty(dir.file("out")));
    for (const auto& entry : fs::directory_iterator(dir.path()))
        EXPECT_EQ(entry.path().filename().string().rfind(".strata-", 0), std::string::npos)
            << entry.path();
}

TEST(Movie, UsageErrors) {
    test::TempDir dir;
    const Result still = shell("'" STRATA_EXECUTABLE "' run '" STRATA_SOURCE_DIR
                               "/workspaces/examples/mesh_opaque.json' --output '" +
                               dir.file("out") + "' --movie '" + dir.file("m.mp4") + "'");
    EXPECT_EQ(still.status, 2);
    EXPECT_NE(still.output.find("--movie '" + dir.file("m.mp4") + "' needs --orbit or --path"),
              std::string::npos)
        << still.output;
    const Result avi = renderMovie(dir, "--movie '" + dir.file("m.avi") + "'");
    EXPECT_EQ(avi.status, 2);
    EXPECT_NE(avi.output.find("the movie must be an .mp4 file"), std::string::npos);
    const Result fps = renderMovie(dir, "--fps 0 --movie '" + dir.file("m.mp4") + "'");
    EXPECT_EQ(fps.status, 2);
    EXPECT_NE(fps.output.find("--fps 0: the frame rate must be 1 to 240"), std::string::npos);
}

// Not a movie, but the same command-line harness: validate refuses a file run would refuse, with
// the reader's own message.
TEST(ValidateDataFiles, ChecksTypesAsRunDoes) {
    test::TempDir dir;
    test::writeText(dir.file("s.vtu"),
                    "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\">"
                    "<PolyData><Piece NumberOfPoints=\"0\"/></PolyData>"
                    "</VTKFile>\n");
    test::writeText(dir.file("ws.json"),
                    "{\"strata\": 1, \"processors\": [{\"id\": \"m\", \"type\": \"MeshSource\", "
                    "\"properties\": {\"file\": \"s.vtu\"}}, {\"id\": \"look\", \"type\": "
                    "\"MeshAppearance\"}, {\"id\": \"collect\", \"type\": \"FragmentCollector\"}, "
                    "{\"id\": \"compose\", \"type\": \"HybridCompositor\"}, {\"id\": \"final\", "
                    "\"type\": \"ImageWriter\"}], \"connections\": [[\"m.mesh\", \"look.input\"], "
                    "[\"look.output\", \"collect.meshes\"], [\"collect.fragments\", "
                    "\"compose.fragments\"], [\"compose.image\", \"final.image\"]]}\n");
    const std::string expected = "MeshSource: '" + dir.file("s.vtu") +
                                 "': cannot read: the file holds a VTK XML PolyData, expected "
                                 "UnstructuredGrid (as its extension .vtu says)\n";
    const Result validate = shell("'" STRATA_EXECUTABLE "' validate '" + dir.file("ws.json") + "'");
    EXPECT_EQ(validate.status, 1);
    EXPECT_EQ(validate.output, "strata: error: " + expected);
    const Result run = shell("'" STRATA_EXECUTABLE "' run '" + dir.file("ws.json") +
                             "' --output '" + dir.file("out") + "'");
    EXPECT_EQ(run.status, 1);
    EXPECT_EQ(run.output, "strata: error: processor 'm' (MeshSource) failed: " + expected);
}

}  // namespace
}  // namespace strata
