// The command line's handling of bad input: exit codes and the one-line messages. These runs
// never reach OpenGL; rendering through the CLI is tested in tests/gl.

#include <gtest/gtest.h>

#include "cli_support.h"

#include <sys/stat.h>
#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

using Result = strata::test::CliResult;
using strata::test::runStrata;

class CliTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("strata_cli_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }

    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name) << text;
        return (dir_ / name).string();
    }

    fs::path dir_;
};

const char* kMeshWorkspace = R"({
  "strata": 1,
  "processors": [
    {"id": "mesh", "type": "MeshSource", "properties": {"file": "missing.stl"}},
    {"id": "collect", "type": "FragmentCollector"},
    {"id": "compose", "type": "HybridCompositor"},
    {"id": "final", "type": "ImageWriter"}
  ],
  "connections": [["mesh.mesh", "collect.meshes"], ["collect.fragments", "compose.fragments"],
                  ["compose.image", "final.image"]]
})";

TEST_F(CliTest, NoSubcommandIsAUsageError) {
    const Result r = runStrata("");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("strata: usage error:"), std::string::npos) << r.output;
}

TEST_F(CliTest, MissingWorkspace) {
    const Result r = runStrata("validate " + (dir_ / "nope.json").string());
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.output,
              "strata: error: " + (dir_ / "nope.json").string() + ": workspace file not found\n");
}

TEST_F(CliTest, MalformedJsonNamesLineAndColumn) {
    const std::string file = write("bad.json", "{\n  \"strata\": 1,\n  \"processors\": [}\n");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find(file + ": malformed JSON at line 3, column 18"), std::string::npos)
        << r.output;
}

TEST_F(CliTest, ValidateReportsAMissingDataFileWithTheSearchPath) {
    const std::string file = write("w.json", kMeshWorkspace);
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("MeshSource: file 'missing.stl' not found (searched: " + dir_.string()),
              std::string::npos)
        << r.output;
}

TEST_F(CliTest, ValidateAcceptsAGoodWorkspace) {
    std::ofstream(dir_ / "tri.stl")
        << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
           "vertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
    std::string text = kMeshWorkspace;
    text.replace(text.find("missing.stl"), 11, "tri.stl");
    const Result r = runStrata("validate " + write("w.json", text));
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("valid (4 processors, 3 connections)"), std::string::npos) << r.output;
}

TEST_F(CliTest, SetUnknownPropertyIsAUsageError) {
    const Result r = runStrata("run " + write("w.json", kMeshWorkspace) + " --set mesh.fiel=x.stl");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--set mesh.fiel: MeshSource 'mesh' has no property 'fiel' (did you "
                            "mean: file?)"),
              std::string::npos)
        << r.output;
}

TEST_F(CliTest, SetOutOfRangeIsAUsageError) {
    const Result r =
        runStrata("run " + write("w.json", kMeshWorkspace) + " --set compose.background=[2,0,0,1]");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(
        r.output.find(
            "--set compose.background: [2, 0, 0, 1] is out of range [0, 1] for each component"),
        std::string::npos)
        << r.output;
}

TEST_F(CliTest, BadSize) {
    const Result r = runStrata("run " + write("w.json", kMeshWorkspace) + " --size 800by600");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("--size '800by600': expected WIDTHxHEIGHT"), std::string::npos)
        << r.output;
}

TEST_F(CliTest, BadGlPlatformVariable) {
    const Result r = runStrata("run " + write("w.json", kMeshWorkspace), "STRATA_GL=bogus");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.output.find("'bogus'"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("device"), std::string::npos) << r.output;
}

TEST_F(CliTest, RuntimeErrorNamesTheProcessorAndLeavesNoOutput) {
    const Result r = runStrata("run " + write("w.json", kMeshWorkspace) + " --output " +
                               (dir_ / "out").string());
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("processor 'mesh' (MeshSource) failed: MeshSource: file "
                            "'missing.stl' not found"),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out" / "final.png"));
    // One line, no stack dump.
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST_F(CliTest, InfoJsonListsEveryProcessor) {
    const Result r = runStrata("info --json");
    // Exit 1 is allowed where OpenGL is unavailable; the processor list comes either way.
    EXPECT_NE(r.output.find("\"FragmentCollector\""), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("\"HybridCompositor\""), std::string::npos);
}

TEST_F(CliTest, ProcessorReferenceInDocsIsCurrent) {
    // docs/processors.md is generated; regenerate it with
    //   build/apps/strata info --markdown > docs/processors.md
    const Result r = runStrata("info --markdown");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(std::string(STRATA_SOURCE_DIR) + "/docs/processors.md");
    const std::string docs((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(docs, r.output) << "docs/processors.md is out of date";
}

// ---- Hostile workspaces and arguments (issue 17) ------------------------------------------

// A triangle as OBJ text and a workspace that saves it with a MeshWriter named `file`: runs
// without OpenGL.
std::string meshWriterWorkspace(const std::string& file) {
    return R"({"strata": 1, "processors": [
      {"id": "mesh", "type": "MeshSource", "properties": {"file": "tri.obj"}},
      {"id": "save", "type": "MeshWriter", "properties": {"file": ")" +
           file + R"("}}],
      "connections": [["mesh.mesh", "save.mesh"]]})";
}

TEST_F(CliTest, MeshWriterCannotWriteOutsideTheOutputFolder) {
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    fs::create_directories(dir_ / "outside");
    for (const std::string& name :
         {(dir_ / "outside" / "abs.stl").string(), std::string("../outside/rel.stl"),
          std::string("../../../../../../../../tmp/deep.ply")}) {
        const Result r = runStrata("run " + write("w.json", meshWriterWorkspace(name)) +
                                   " --output " + (dir_ / "out").string());
        EXPECT_EQ(r.exitCode, 1) << name << ": " << r.output;
        EXPECT_NE(r.output.find("MeshWriter 'save': file: '" + name +
                                "' is outside the output folder '" + (dir_ / "out").string() + "'"),
                  std::string::npos)
            << r.output;
        EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    }
    EXPECT_TRUE(fs::is_empty(dir_ / "outside"));
    EXPECT_FALSE(fs::exists("/tmp/deep.ply"));
}

TEST_F(CliTest, MeshWriterWritesInsideTheOutputFolderAndAllowedFolders) {
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    Result r = runStrata("run " + write("w.json", meshWriterWorkspace("meshes/tri.stl")) +
                         " --output " + (dir_ / "out").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    // Binary STL: 80-byte header, a count and 50 bytes for the one triangle.
    EXPECT_EQ(fs::file_size(dir_ / "out" / "meshes" / "tri.stl"), 134u);
    const std::string elsewhere = (dir_ / "elsewhere" / "tri.ply").string();
    r = runStrata("run " + write("w2.json", meshWriterWorkspace(elsewhere)) + " --output " +
                  (dir_ / "out").string() + " --allow-write " + (dir_ / "elsewhere").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::is_regular_file(elsewhere));
}

TEST_F(CliTest, EmptyOutputFolderIsAUsageError) {
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const Result r =
        runStrata("run " + write("w.json", meshWriterWorkspace("tri.stl")) + " --output ''");
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_EQ(r.output, "strata: usage error: --output: the folder name is empty\n");
}

TEST_F(CliTest, StatsToADeviceKeepsTheDevice) {
    write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const fs::path fifo = dir_ / "stats.fifo";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    // Nobody reads the FIFO: a clear error, no hang, and the FIFO is still one.
    Result r = runStrata("run " + write("w.json", meshWriterWorkspace("tri.stl")) + " --output " +
                         (dir_ / "out").string() + " --stats " + fifo.string());
    EXPECT_EQ(r.exitCode, 1) << r.output;
    EXPECT_NE(r.output.find("cannot write '" + fifo.string() +
                            "': it is a FIFO that no process is reading"),
              std::string::npos)
        << r.output;
    EXPECT_TRUE(fs::is_fifo(fifo));
    r = runStrata("run " + (dir_ / "w.json").string() + " --output " + (dir_ / "out").string() +
                  " --stats /dev/null");
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::is_character_file("/dev/null"));
}

TEST_F(CliTest, DuplicateKeysAreErrors) {
    const std::string file = write("dup.json", R"({"strata": 1, "processors": [
      {"id": "a", "type": "MeshSource", "properties": {"file": "x.stl", "file": "y.stl"}}]})");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.output, "strata: error: " + file +
                            ": processors[0].properties: duplicate key \"file\" (each key may "
                            "appear once in an object)\n");
}

TEST_F(CliTest, NumberOverflowNamesTheFileAndLine) {
    const std::string file = write("big.json", "{\"strata\": 1,\n \"processors\": [1e999]}");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("strata: error: " + file + ": malformed JSON at line 2, column"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("number overflow parsing '1e999'"), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

TEST_F(CliTest, DeepNestingIsRefusedWithoutCrashing) {
    const std::string file =
        write("deep.json", "{\"strata\": 1, \"processors\": " + std::string(100000, '[') +
                               std::string(100000, ']') + "}");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1) << r.output.substr(0, 300);
    EXPECT_NE(r.output.find(": nested deeper than 64 levels"), std::string::npos)
        << r.output.substr(0, 300);
    // The same through --set.
    const std::string ok =
        write("ok.json", R"({"strata": 1, "processors": [{"id": "a", "type": "MeshSource"}]})");
    const Result s = runStrata("run " + ok + " '--set=a.file=" + std::string(5000, '[') +
                               std::string(5000, ']') + "'");
    EXPECT_EQ(s.exitCode, 2) << s.output.substr(0, 300);
    EXPECT_NE(s.output.find("nested deeper than 64 levels"), std::string::npos)
        << s.output.substr(0, 300);
}

TEST_F(CliTest, NewlineInAnIdStaysOnOneLine) {
    const std::string file =
        write("nl.json", R"({"strata": 1, "processors": [{"id": "a\nb", "type": "MeshSource"}]})");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.output,
              "strata: error: " + file +
                  ": processors[0].id: invalid processor identifier \"a\\nb\" (use up to 128 "
                  "letters, digits, '_' and '-', not starting with a digit or '-')\n");
}

TEST_F(CliTest, OverlongIdIsRefusedClearly) {
    const std::string id(245, 'a');
    const std::string file = write("long.json", R"({"strata": 1, "processors": [{"id": ")" + id +
                                                    R"(", "type": "ImageWriter"}]})");
    const Result r = runStrata("validate " + file);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("processors[0].id: invalid processor identifier \"aaaa"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("(245 bytes) (use up to 128 letters"), std::string::npos) << r.output;
}

}  // namespace
