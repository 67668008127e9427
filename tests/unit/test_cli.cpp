// The command line's handling of bad input: exit codes and the one-line messages. These runs
// never reach OpenGL; rendering through the CLI is tested in tests/gl.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

namespace {

namespace fs = std::filesystem;

struct Result {
    int exitCode;
    std::string output;  // stdout and stderr together
};

Result runStrata(const std::string& arguments, const std::string& environment = "") {
    const std::string command =
        environment + " " + std::string(STRATA_EXECUTABLE) + " " + arguments + " 2>&1";
    Result r{-1, ""};
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe)) r.output += buffer.data();
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

class CliTest : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("strata_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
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
    EXPECT_EQ(r.output, "strata: error: " + (dir_ / "nope.json").string() +
                            ": workspace file not found\n");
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
    std::ofstream(dir_ / "tri.stl") << "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n"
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
    EXPECT_NE(r.output.find("--set compose.background: [2, 0, 0, 1] is out of range [0, 1] for each component"),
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
    const Result r =
        runStrata("run " + write("w.json", kMeshWorkspace) + " --output " + (dir_ / "out").string());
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

}  // namespace
