// The editor's session (apps/editor/session.h) without HTTP: edits through the engine,
// refusals that change nothing, undo/redo, saves, the render thread and edits from several
// threads at once (run under the sanitizers too; the page's tests are tests/python/test_editor.py).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/error.h"
#include "core/workspace.h"
#include "editor/session.h"
#include "hybrid/hybrid_module.h"

namespace strata::editor {
namespace {

namespace fs = std::filesystem;

const char* kWorkspace = R"({
  "strata": 1,
  "processors": [
    {"id": "mesh", "type": "MeshSource", "properties": {"file": "carotid_lumen.vtp"}},
    {"id": "look", "type": "MeshAppearance", "properties": {"opacity": 0.5}},
    {"id": "collect", "type": "FragmentCollector", "properties": {"size": [48, 32],
     "camera": {"from": [206.5, -4.0, 88.25], "to": [137.5, 104.0, 23.0], "up": [0, 0, 1],
                "near": 1.0, "far": 2000.0}}},
    {"id": "compose", "type": "HybridCompositor"}
  ],
  "connections": [["mesh.mesh", "look.input"], ["look.output", "collect.meshes"],
                  ["collect.fragments", "compose.fragments"]],
  "links": []
})";

std::string read(const fs::path& file) {
    std::ifstream in(file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

class SessionTest : public ::testing::Test {
protected:
    void SetUp() override {
        registerHybridModule(factory);
        folder =
            fs::temp_directory_path() /
            ("strata_session_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
             "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(folder);
        fs::create_directories(folder);
        file = folder / "scene.json";
        std::ofstream(file) << kWorkspace;
    }
    void TearDown() override { fs::remove_all(folder); }

    Json value(Session& session, const std::string& id, const std::string& property) {
        const Json state = session.state();  // held: the loop reads into it
        for (const auto& node : state["nodes"])
            if (node["id"] == id)
                for (const auto& p : node["properties"])
                    if (p["identifier"] == property)
                        return p["value"];
        return nullptr;
    }

    ProcessorFactory factory;
    fs::path folder, file;
};

TEST_F(SessionTest, RendersThePreviewAndRerendersAfterAnEdit) {
    Session session(factory, file);
    const auto first = session.waitForRender(0, std::chrono::seconds(120));
    ASSERT_GE(first, 1u);
    auto [number, png] = session.preview();
    ASSERT_FALSE(png.empty()) << session.state()["preview"].dump();
    EXPECT_EQ(png.substr(1, 3), "PNG");
    session.edit({{"op", "set"}, {"path", "look.opacity"}, {"value", 0.25}});
    EXPECT_GT(session.waitForRender(number, std::chrono::seconds(120)), number);
    EXPECT_EQ(session.preview().second.empty(), false);
    const Json state = session.state();
    EXPECT_TRUE(state["dirty"].get<bool>());
    EXPECT_EQ(state["preview"]["port"], "compose.image");
    EXPECT_EQ(state["preview"]["error"], "");
}

TEST_F(SessionTest, RefusedEditsChangeNothing) {
    Session session(factory, file);
    const Json before = session.state()["workspace"];
    EXPECT_THROW(
        {
            try {
                session.edit({{"op", "set"}, {"path", "look.opacity"}, {"value", 3}});
            } catch (const Error& e) {
                EXPECT_STREQ(e.what(), "look.opacity: 3 is out of range [0, 1]");
                throw;
            }
        },
        Error);
    EXPECT_THROW(
        session.edit({{"op", "connect"}, {"from", "mesh.mesh"}, {"to", "compose.fragments"}}),
        Error);
    EXPECT_THROW(session.edit({{"op", "remove"}, {"ids", {"look", "nothere"}}}), Error);
    EXPECT_THROW(session.edit({{"op", "paste"},
                               {"processors",
                                {{{"id", "x"},
                                  {"type", "MeshAppearance"},
                                  {"properties", {{"opacity", 0.5}, {"nope", 1}}}}}}}),
                 Error);
    EXPECT_THROW(session.edit({{"op", "frobnicate"}}), Error);
    EXPECT_THROW(session.save("../elsewhere.json"), Error);
    EXPECT_THROW(session.save("sub/elsewhere.json"), Error);
    const Json after = session.state();
    EXPECT_EQ(after["workspace"], before);
    EXPECT_FALSE(after["canUndo"].get<bool>());
    EXPECT_FALSE(after["dirty"].get<bool>());
}

TEST_F(SessionTest, UndoRedoAndMergedSteps) {
    Session session(factory, file);
    // A slider dragged: three values of one property are one step.
    for (double v : {0.1, 0.2, 0.3})
        session.edit({{"op", "set"}, {"path", "look.opacity"}, {"value", v}});
    session.edit({{"op", "add"}, {"type", "IsoSurface"}, {"x", 5}, {"y", 6}});
    EXPECT_EQ(session.state()["nodes"].size(), 5u);
    session.undo();
    EXPECT_EQ(session.state()["nodes"].size(), 4u);
    EXPECT_DOUBLE_EQ(value(session, "look", "opacity").get<double>(), 0.3);
    session.undo();
    EXPECT_DOUBLE_EQ(value(session, "look", "opacity").get<double>(), 0.5);
    EXPECT_FALSE(session.state()["dirty"].get<bool>());
    EXPECT_THROW(session.undo(), Error);
    session.redo();
    session.redo();
    EXPECT_EQ(session.state()["nodes"].size(), 5u);
    EXPECT_THROW(session.redo(), Error);
    // A camera drag is one step and leaves cameraMoving off after the release.
    session.camera({{"id", "collect"}, {"action", "orbit"}, {"dx", 10}, {"dy", 0}});
    EXPECT_TRUE(value(session, "collect", "cameraMoving").get<bool>());
    session.camera({{"id", "collect"}, {"action", "orbit"}, {"dx", 10}, {"dy", 5}});
    session.camera({{"id", "collect"}, {"action", "release"}});
    EXPECT_FALSE(value(session, "collect", "cameraMoving").get<bool>());
    const Json moved = value(session, "collect", "camera");
    session.undo();
    EXPECT_NE(value(session, "collect", "camera"), moved);
    EXPECT_FALSE(value(session, "collect", "cameraMoving").get<bool>());
}

TEST_F(SessionTest, SavesTheCommandLinesFormat) {
    Session session(factory, file);
    session.edit({{"op", "move"}, {"positions", {{"look", {100, 50}}}}});
    session.save("");
    Network network;
    Workspace::load(network, factory, file);
    EXPECT_EQ(read(file), Workspace::toString(network));
    EXPECT_EQ(network.editorPositions().at("look"), glm::dvec2(100, 50));
    EXPECT_FALSE(session.state()["dirty"].get<bool>());
    session.save("copy.json");
    EXPECT_EQ(read(folder / "copy.json"), read(file));
    EXPECT_EQ(session.state()["file"], (folder / "copy.json").string());
}

TEST_F(SessionTest, ANewWorkspaceStartsEmpty) {
    Session session(factory, folder / "new.json");
    EXPECT_TRUE(session.state()["nodes"].empty());
    session.edit({{"op", "add"}, {"type", "MeshSource"}});
    session.edit({{"op", "paste"},
                  {"processors", {{{"id", "meshSource1"}, {"type", "MeshSource"}}}},
                  {"connections", Json::array()}});
    const Json nodes = session.state()["nodes"];
    ASSERT_EQ(nodes.size(), 2u);
    EXPECT_EQ(nodes[1]["id"], "meshSource2");
    EXPECT_THROW(Session(factory, folder / "missing_folder" / "x.json"), Error);
    EXPECT_THROW(Session(factory, folder / "notjson.txt"), Error);
}

TEST_F(SessionTest, EditsFromSeveralThreadsWhileRendering) {
    Session session(factory, file);
    std::vector<std::thread> threads;
    std::atomic<int> refused{0};
    for (int t = 0; t < 4; ++t) {
        threads.emplace_back([&, t] {
            for (int i = 0; i < 10; ++i) {
                try {
                    session.edit(
                        {{"op", "set"}, {"path", "look.opacity"}, {"value", 0.1 * (t + 1)}});
                    session.camera({{"id", "collect"}, {"action", "orbit"}, {"dx", 3}, {"dy", 0}});
                    session.state();
                    session.preview();
                    if (i % 3 == 0)
                        session.undo();
                } catch (const Error&) {
                    ++refused;  // an undo with nothing to undo
                }
            }
        });
    }
    for (auto& thread : threads)
        thread.join();
    session.camera({{"id", "collect"}, {"action", "release"}});
    const auto n = session.state()["preview"]["number"].get<std::uint64_t>();
    session.waitForRender(n, std::chrono::seconds(120));
    EXPECT_EQ(session.state()["preview"]["error"], "");
    EXPECT_FALSE(session.preview().second.empty());
}

}  // namespace
}  // namespace strata::editor
