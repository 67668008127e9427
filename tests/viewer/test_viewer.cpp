// The viewer opens a real GLFW window under Xvfb, renders the workspace, follows a scripted
// camera path and writes screenshots read back from the window; the test checks what they show
// against what `strata run` writes for the same cameras.

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
extern "C" void __asan_init();
#endif

#include "core/json_format.h"
#include "io/image_io.h"
#include "io/srgb.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

int runCommand(const std::string& command, std::string& output) {
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe)
        return -1;
    char buffer[4096];
    while (std::fgets(buffer, sizeof buffer, pipe))
        output += buffer;
    const int status = pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// What goes in front of `strata view` in the command. Under AddressSanitizer: Mesa's
// swrast_dri.so, which GLX loads for the window and unloads when GLFW terminates, before
// LeakSanitizer looks at the heap; two blocks of 56 bytes the driver still points to from its
// own data then look leaked, from "<unknown module>" (the sanitizer run of issue 17). With the
// driver preloaded it stays mapped, those blocks stay reachable, and LeakSanitizer still checks
// everything Strata allocates (docs/reliability.md). The ASan runtime must come first.
std::string viewerPrefix() {
#if defined(__SANITIZE_ADDRESS__)
    const char* driver = "/usr/lib/x86_64-linux-gnu/dri/swrast_dri.so";
    Dl_info asan{};
    if (fs::exists(driver) && dladdr(reinterpret_cast<void*>(&__asan_init), &asan) &&
        asan.dli_fname) {
        return std::string("env LD_PRELOAD=") + asan.dli_fname + ":" + driver + " ";
    }
#endif
    return "";
}

// A linear channel as the 8-bit sRGB value a PNG stores.
int srgb8(float linear) {
    return static_cast<int>(std::lround(linearToSrgb(std::clamp(linear, 0.0f, 1.0f)) * 255.0f));
}

double meanDifference(const Image& a, const Image& b) {
    double sum = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        sum += glm::length(glm::vec3(a.color[i]) - glm::vec3(b.color[i]));
    }
    return sum / double(a.color.size());
}

TEST(Viewer, OpensRendersFollowsAScriptAndCloses) {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "xvfb-run missing";
    const fs::path dir = fs::temp_directory_path() / "strata_viewer_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "script.json") << R"([
        {"screenshot": ")" << (dir / "start.png").string()
                                       << R"("},
        {"orbit": [40, 0]},
        {"screenshot": ")" << (dir / "orbited.png").string()
                                       << R"("},
        {"key": "c"},
        {"screenshot": ")" << (dir / "complexity.png").string()
                                       << R"("}
    ])";
    std::string output;
    const int code =
        runCommand("xvfb-run -a -s '-screen 0 640x480x24' " + viewerPrefix() +
                       std::string(STRATA_EXECUTABLE) + " view " +
                       STRATA_SOURCE_DIR
                       "/tests/regression/cases/transparent_vessel/workspace.json --script " +
                       (dir / "script.json").string(),
                   output);
    ASSERT_EQ(code, 0) << output;

    const Image start = readImage((dir / "start.png").string());
    const Image orbited = readImage((dir / "orbited.png").string());
    const Image complexity = readImage((dir / "complexity.png").string());
    ASSERT_EQ(start.width, 160);  // the workspace's FragmentCollector size
    ASSERT_EQ(start.height, 120);
    // The window shows the scene, not a cleared screen: the vessel's red stands out from the
    // dark blue-grey background somewhere.
    bool red = false;
    for (const auto& c : start.color)
        red = red || (c.r > 0.2f && c.r > 2.0f * c.b);
    EXPECT_TRUE(red);
    // Orbiting moved the camera; the complexity view is another picture.
    EXPECT_GT(meanDifference(start, orbited), 0.01);
    EXPECT_GT(meanDifference(orbited, complexity), 0.01);

    // What the window showed is what `strata run` writes for the same workspace and camera:
    // --orbit 9 turns the camera by 40 degrees a frame, so its frame 1 is the orbited view, and
    // the complexity writer's frame 1 is the complexity view. The window is 8-bit sRGB (the
    // display shader encodes on the GPU, the PNG writer on the CPU): one step of rounding is
    // allowed for a GPU whose pow() differs; llvmpipe gives the same bytes (0 measured).
    output.clear();
    ASSERT_EQ(runCommand(std::string(STRATA_EXECUTABLE) +
                             " run " STRATA_SOURCE_DIR "/tests/regression/cases/"
                             "transparent_vessel/workspace.json "
                             "--orbit 9 --output " +
                             (dir / "run").string(),
                         output),
              0)
        << output;
    const struct {
        const Image& shown;
        const char* written;
    } pairs[] = {{start, "image_0000.png"},
                 {orbited, "image_0001.png"},
                 {complexity, "complexity_0001.png"}};
    for (const auto& pair : pairs) {
        const Image written = readImage((dir / "run" / pair.written).string());
        ASSERT_EQ(written.width, pair.shown.width) << pair.written;
        ASSERT_EQ(written.height, pair.shown.height) << pair.written;
        int worst = 0;
        for (std::size_t i = 0; i < written.color.size(); ++i) {
            for (int k = 0; k < 3; ++k) {
                worst = std::max(
                    worst, std::abs(srgb8(written.color[i][k]) - srgb8(pair.shown.color[i][k])));
            }
        }
        EXPECT_LE(worst, 1) << pair.written << " against the window";
    }
    fs::remove_all(dir);
}

TEST(Viewer, BadScriptIsAClearError) {
    if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "xvfb-run missing";
    const fs::path script = fs::temp_directory_path() / "strata_viewer_bad_script.json";
    std::ofstream(script) << R"([{"spin": 3}])";
    std::string output;
    const int code =
        runCommand("xvfb-run -a " + viewerPrefix() + std::string(STRATA_EXECUTABLE) +
                       " view " STRATA_SOURCE_DIR
                       "/tests/regression/cases/mesh_opaque/workspace.json --hidden --script " +
                       script.string(),
                   output);
    EXPECT_EQ(code, 1);
    EXPECT_NE(output.find(script.string() + ": [0]: unknown step 'spin'"), std::string::npos)
        << output;
    fs::remove(script);
}

// Batch camera paths through `strata run`: numbered frames, each a different view.
TEST(RunAnimation, OrbitAndCameraPathWriteNumberedFrames) {
    const fs::path dir = fs::temp_directory_path() / "strata_animation_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string source =
        STRATA_SOURCE_DIR "/tests/regression/cases/mesh_opaque/workspace.json";
    std::ifstream in(source);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // Add a camera path and point the mesh at the project's data folder.
    text.replace(text.rfind("\"links\": []"), 12,
                 R"("links": [], "cameraPaths": {"turn": {"camera": "collect.camera", "frames": 3,
                   "keyframes": [{"from": [137.5, -45, 75], "to": [137.5, 104, 23], "up": [0, 0, 1]},
                                 {"from": [260, 104, 60], "to": [137.5, 104, 23], "up": [0, 0, 1]}]}})");
    std::ofstream(dir / "w.json") << text;

    std::string output;
    ASSERT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "w.json").string() +
                             " --orbit 4 --output " + (dir / "orbit").string(),
                         output),
              0)
        << output;
    EXPECT_NE(output.find("frame 4/4"), std::string::npos) << output;
    std::vector<Image> frames;
    for (int i = 0; i < 4; ++i) {
        const fs::path file = dir / "orbit" / ("image_000" + std::to_string(i) + ".png");
        ASSERT_TRUE(fs::exists(file)) << file;
        frames.push_back(readImage(file.string()));
    }
    EXPECT_GT(meanDifference(frames[0], frames[1]), 0.005);

    output.clear();
    ASSERT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "w.json").string() +
                             " --path turn --output " + (dir / "path").string(),
                         output),
              0)
        << output;
    EXPECT_TRUE(fs::exists(dir / "path" / "image_0002.png"));
    EXPECT_FALSE(fs::exists(dir / "path" / "image_0003.png"));

    output.clear();
    EXPECT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "w.json").string() +
                             " --path spin",
                         output),
              2);
    EXPECT_NE(output.find("--path 'spin': the workspace has no such camera path (paths: turn)"),
              std::string::npos)
        << output;
    fs::remove_all(dir);
}

// A camera path's `properties` animate other properties with the camera: here the time of a
// .pvd series, so each frame shows its own step and only what reads the series re-runs.
TEST(RunAnimation, CameraPathAnimatesASeriesTime) {
    const fs::path dir = fs::temp_directory_path() / "strata_animation_series_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    // Three 2x2x2 steps of one value each: 0.2, 0.5 and 0.9.
    const double values[] = {0.2, 0.5, 0.9};
    std::string pvd =
        R"(<?xml version="1.0"?><VTKFile type="Collection" version="0.1"><Collection>)";
    for (int s = 0; s < 3; ++s) {
        const std::string v = std::to_string(values[s]);
        std::ofstream(dir / ("t" + std::to_string(s) + ".vti"))
            << R"(<?xml version="1.0"?><VTKFile type="ImageData" version="0.1" byte_order="LittleEndian">)"
            << R"(<ImageData WholeExtent="0 1 0 1 0 1" Origin="-1 -1 -1" Spacing="2 2 2">)"
            << R"(<Piece Extent="0 1 0 1 0 1"><PointData Scalars="s">)"
            << R"(<DataArray type="Float32" Name="s" format="ascii">)";
        for (int i = 0; i < 8; ++i)
            std::ofstream(dir / ("t" + std::to_string(s) + ".vti"), std::ios::app) << v << " ";
        std::ofstream(dir / ("t" + std::to_string(s) + ".vti"), std::ios::app)
            << "</DataArray></PointData></Piece></ImageData></VTKFile>\n";
        pvd += R"(<DataSet timestep=")" + std::to_string(s * 10) + R"(" file="t)" +
               std::to_string(s) + R"(.vti"/>)";
    }
    std::ofstream(dir / "run.pvd") << pvd << "</Collection></VTKFile>\n";
    std::ofstream(dir / "w.json") << R"({"strata": 1, "processors": [
      {"id": "series", "type": "VolumeSource", "properties": {"file": "run.pvd", "field": "s"}},
      {"id": "look", "type": "VolumeAppearance", "properties": {"transferFunction":
          {"range": [0, 1], "points": [[0, 0, 0, 0, 0.8], [1, 1, 1, 1, 0.8]]}}},
      {"id": "box", "type": "MeshSource", "properties": {"file": ")" STRATA_SOURCE_DIR
                                     R"(/data/carotid_lumen.vtp"}},
      {"id": "collect", "type": "FragmentCollector", "properties": {"size": [32, 32],
          "camera": {"from": [0, 0, 6], "to": [0, 0, 0], "up": [0, 1, 0], "fovY": 20}}},
      {"id": "compose", "type": "HybridCompositor"},
      {"id": "image", "type": "ImageWriter", "properties": {"format": "exr"}}],
     "connections": [["series.volume", "look.input"], ["look.output", "compose.volumes"],
                     ["box.mesh", "collect.meshes"],
                     ["collect.fragments", "compose.fragments"], ["compose.image", "image.image"]],
     "cameraPaths": {"steps": {"camera": "collect.camera", "frames": 5,
         "keyframes": [{"from": [0, 0, 6], "up": [0, 1, 0], "fovY": 20},
                       {"from": [0, 0, 6], "up": [0, 1, 0], "fovY": 20},
                       {"from": [0, 0, 6], "up": [0, 1, 0], "fovY": 20}],
         "properties": {"series.time": [0, 1, 2]}}}})";

    std::string output;
    ASSERT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "w.json").string() +
                             " --path steps --output " + (dir / "out").string() + " --stats " +
                             (dir / "stats.json").string(),
                         output),
              0)
        << output;
    // Frames 0..4 sit at keyframe positions 0, 0.5, 1, 1.5, 2: time indices 0, 0.5, 1, 1.5, 2,
    // which round to the steps 0, 1 (0.5 rounds away from zero), 1, 2, 2.
    const int expectedStep[] = {0, 1, 1, 2, 2};
    // The grey map makes the centre pixel brighter for a larger value: one level per step.
    std::vector<double> red;
    for (int i = 0; i < 5; ++i) {
        const Image image =
            readImage((dir / "out" / ("image_000" + std::to_string(i) + ".exr")).string());
        red.push_back(image.at(16, 16).r);
    }
    EXPECT_LT(red[0], red[1]);
    EXPECT_EQ(red[1], red[2]);
    EXPECT_LT(red[2], red[3]);
    EXPECT_EQ(red[3], red[4]);
    std::ifstream statsIn(dir / "stats.json");
    const Json stats = Json::parse(statsIn);
    ASSERT_EQ(stats["frames"].size(), 5u);
    for (int i = 0; i < 5; ++i) {
        std::vector<std::string> ran;
        for (const Json& r : stats["frames"][i]["ran"])
            ran.push_back(r["id"].get<std::string>());
        // The first frame runs everything. Then every frame's new time runs the source, which
        // keeps its volume when the time selects the step it holds: only a new step runs what
        // reads it, and the mesh (no time) never runs again.
        if (i == 0) {
            EXPECT_EQ(std::count(ran.begin(), ran.end(), "box"), 1);
            continue;
        }
        const bool newStep = expectedStep[i] != expectedStep[i - 1];
        EXPECT_EQ(std::count(ran.begin(), ran.end(), "series"), 1) << i;
        EXPECT_EQ(std::count(ran.begin(), ran.end(), "look") == 1, newStep) << i;
        EXPECT_EQ(std::count(ran.begin(), ran.end(), "box"), 0) << i;
        for (const Json& r : stats["frames"][i]["ran"]) {
            if (r["id"] == "series") {
                EXPECT_EQ(r["statistics"]["series"]["step"], expectedStep[i]) << i;
            }
        }
    }

    // A value the property refuses fails before anything renders, naming the path and frame.
    std::string text;
    {
        std::ifstream in(dir / "w.json");
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    text.replace(text.find("[0, 1, 2]"), 9, R"([0, 1, "late"])");
    std::ofstream(dir / "bad.json") << text;
    fs::remove_all(dir / "out");
    output.clear();
    EXPECT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "bad.json").string() +
                             " --path steps --output " + (dir / "out").string(),
                         output),
              1);
    EXPECT_NE(output.find("cameraPaths.steps.properties.series.time (frame 4)"), std::string::npos)
        << output;
    EXPECT_FALSE(fs::exists(dir / "out" / "image_0000.exr"));
    // One value per keyframe, checked when the workspace loads.
    text.replace(text.find(R"([0, 1, "late"])"), 14, "[0, 1]");
    std::ofstream(dir / "bad.json", std::ios::trunc) << text;
    output.clear();
    EXPECT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "bad.json").string() +
                             " --path steps",
                         output),
              1);
    EXPECT_NE(output.find("cameraPaths.steps.properties.series.time: expected an array of 3 "
                          "values, one per keyframe"),
              std::string::npos)
        << output;
    // A property that does not exist, checked when the workspace loads.
    text.replace(text.find(R"("series.time": [0, 1])"), 21, R"("series.tyme": [0, 1, 2])");
    std::ofstream(dir / "bad.json", std::ios::trunc) << text;
    output.clear();
    EXPECT_EQ(runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "bad.json").string() +
                             " --path steps",
                         output),
              1);
    EXPECT_NE(output.find("bad.json: cameraPaths.steps.properties.series.tyme: VolumeSource "
                          "'series' has no property 'tyme'"),
              std::string::npos)
        << output;
    // A sweep of the property the path animates is refused before anything renders.
    output.clear();
    EXPECT_EQ(
        runCommand(std::string(STRATA_EXECUTABLE) + " run " + (dir / "w.json").string() +
                       " --path steps --sweep series.time=0,1 --output " + (dir / "out").string(),
                   output),
        2);
    EXPECT_NE(output.find("--sweep series.time: camera path 'steps' animates that property"),
              std::string::npos)
        << output;
    EXPECT_FALSE(fs::exists(dir / "out" / "image_0000.exr"));
    fs::remove_all(dir);
}

}  // namespace
}  // namespace strata
