#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

// Checks that the binding-point header is valid C++ as well as GLSL (compiled below).
#include "glsl/util/bindings.h"

#include "core/error.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "gl/shader_source.h"

namespace strata::gl {
namespace {

namespace fs = std::filesystem;

class GlShaderTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { ShaderSearchPath::addDirectory(STRATA_TEST_GLSL_DIR); }
    void SetUp() override { Context::shared(); }
};

// Preprocessing alone needs no context.
class ShaderSourceTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() { ShaderSearchPath::addDirectory(STRATA_TEST_GLSL_DIR); }
};

bool contains(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}

std::size_t countOf(const std::string& text, const std::string& part) {
    std::size_t count = 0;
    for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1))
        ++count;
    return count;
}

std::string compileError(const std::string& path, const std::vector<ShaderDefine>& defines) {
    try {
        Program::compute(path, defines);
    } catch (const Error& error) {
        return error.what();
    }
    return "(compiled without error)";
}

std::string preprocessError(const std::string& path) {
    try {
        preprocessShader(path);
    } catch (const Error& error) {
        return error.what();
    }
    return "(preprocessed without error)";
}

std::vector<std::uint32_t> runOnce(const Program& program, std::size_t count) {
    Buffer buffer(count * sizeof(std::uint32_t));
    buffer.clear(0);
    buffer.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    program.dispatch(glm::uvec3(1));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    return buffer.download<std::uint32_t>();
}

TEST_F(ShaderSourceTest, IncludesAreResolvedOnce) {
    const ShaderSource source = preprocessShader("test/include_once.comp");
    EXPECT_EQ(source.files,
              (std::vector<std::string>{"test/include_once.comp", "test/a.glsl", "test/b.glsl"}));
    EXPECT_EQ(countOf(source.text, "uint valueA()"), 1u) << source.text;
    EXPECT_EQ(countOf(source.text, "uint valueB()"), 1u) << source.text;
    EXPECT_FALSE(contains(source.text, "#include")) << source.text;
    EXPECT_FALSE(contains(source.text, "#pragma once")) << source.text;
}

TEST_F(ShaderSourceTest, VersionStaysFirstThenDefines) {
    const ShaderSource source =
        preprocessShader("test/error_in_entry.comp", {{"STRATA_A", "1"}, {"STRATA_FLAG", ""}});
    // The comment block before #version is dropped; a.glsl follows the defines directly.
    EXPECT_EQ(source.text.rfind("#version 450 core\n#define STRATA_A 1\n#define STRATA_FLAG\n"
                                "// Included twice",
                                0),
              0u)
        << source.text;
    EXPECT_EQ(source.location(1), "glsl/test/error_in_entry.comp(3)");
    EXPECT_EQ(source.location(2), "<defines from C++>(1)");
    EXPECT_EQ(source.location(4), "glsl/test/a.glsl(1)");
    EXPECT_EQ(source.location(0), "");
    EXPECT_EQ(source.location(source.lines.size() + 1), "");
}

// Every line of the preprocessed text must be the line its origin names, in every file.
TEST_F(ShaderSourceTest, LineOriginsAreExact) {
    for (const char* path :
         {"test/include_once.comp", "test/error_in_entry.comp", "test/error_in_include.comp",
          "test/error_nested.comp", "test/cycle.comp"}) {
        const ShaderSource source = preprocessShader(path, {{"STRATA_A", "1"}});
        std::vector<std::vector<std::string>> fileLines;
        for (const std::string& file : source.files) {
            std::ifstream in(ShaderSearchPath::find(file));
            std::vector<std::string> lines;
            for (std::string line; std::getline(in, line);)
                lines.push_back(line);
            fileLines.push_back(std::move(lines));
        }
        std::istringstream text(source.text);
        std::size_t textLine = 0;
        for (std::string line; std::getline(text, line);) {
            ASSERT_LT(textLine, source.lines.size()) << path;
            const ShaderSource::Origin origin = source.lines[textLine++];
            if (origin.file == ShaderSource::Origin::kDefines) {
                EXPECT_EQ(line, "#define STRATA_A 1") << path;
                continue;
            }
            ASSERT_LT(origin.file, fileLines.size()) << path;
            ASSERT_GE(origin.line, 1u) << path;
            ASSERT_LE(origin.line, fileLines[origin.file].size()) << path;
            EXPECT_EQ(line, fileLines[origin.file][origin.line - 1])
                << path << " text line " << textLine << " claims to be "
                << source.location(textLine);
        }
        EXPECT_EQ(textLine, source.lines.size()) << path;
    }
}

TEST_F(ShaderSourceTest, IncludeCycleEnds) {
    const ShaderSource source = preprocessShader("test/cycle.comp");
    EXPECT_EQ(source.files, (std::vector<std::string>{"test/cycle.comp", "test/cycle_a.glsl",
                                                      "test/cycle_b.glsl"}));
    EXPECT_EQ(countOf(source.text, "uint cycleA()"), 1u);
    EXPECT_EQ(countOf(source.text, "uint cycleB()"), 1u);
}

TEST_F(ShaderSourceTest, PreprocessErrorsNameFileAndLine) {
    struct Row {
        const char* path;
        const char* expected;
    };
    const Row rows[] = {
        {"test/missing_include.comp",
         "glsl/test/missing_include.comp(3): cannot include 'util/nope.glsl': not found "
         "(searched: "},
        {"test/parent_include.comp",
         "glsl/test/parent_include.comp(2): cannot include '../secret.glsl': '..' is not "
         "allowed"},
        {"test/no_version.comp", "glsl/test/no_version.comp(3): expected #version"},
        {"test/version_in_include.comp",
         "glsl/test/has_version.glsl(1): #version belongs in the entry shader only"},
        {"../test/a.glsl", "shader '../test/a.glsl': '..' is not allowed"},
    };
    for (const Row& row : rows) {
        const std::string message = preprocessError(row.path);
        EXPECT_TRUE(contains(message, row.expected))
            << row.path << "\n  expected: " << row.expected << "\n  got:      " << message;
    }
}

// '#include NAME' takes the path from the define NAME given from C++ (how a resolve variant
// picks its A-buffer layout's file); a missing define or a value that is no path is an error
// naming the line.
TEST_F(ShaderSourceTest, ComputedIncludeTakesThePathFromADefine) {
    const ShaderSource source =
        preprocessShader("test/computed_include.comp", {{"STRATA_PICK", "\"test/a.glsl\""}});
    EXPECT_EQ(source.files,
              (std::vector<std::string>{"test/computed_include.comp", "test/a.glsl"}));
    EXPECT_EQ(countOf(source.text, "uint valueA()"), 1u) << source.text;
    EXPECT_FALSE(contains(source.text, "#include")) << source.text;

    struct Row {
        std::vector<ShaderDefine> defines;
        const char* expected;
    };
    const Row rows[] = {
        {{},
         "glsl/test/computed_include.comp(3): #include STRATA_PICK: no define 'STRATA_PICK' "
         "was given from C++"},
        {{{"STRATA_PICK", "test/a.glsl"}},
         "glsl/test/computed_include.comp(3): #include STRATA_PICK: its value test/a.glsl is "
         "not a quoted path"},
        {{{"STRATA_PICK", "\"../a.glsl\""}},
         "glsl/test/computed_include.comp(3): cannot include '../a.glsl': '..' is not allowed"},
    };
    for (const Row& row : rows) {
        std::string message = "(preprocessed without error)";
        try {
            preprocessShader("test/computed_include.comp", row.defines);
        } catch (const Error& error) {
            message = error.what();
        }
        EXPECT_TRUE(contains(message, row.expected))
            << "expected: " << row.expected << "\n  got:      " << message;
    }
}

TEST_F(ShaderSourceTest, MissingEntryListsSearchedDirectories) {
    const std::string message = preprocessError("test/does_not_exist.comp");
    EXPECT_EQ(message.rfind("shader 'test/does_not_exist.comp' not found (searched: ", 0), 0u)
        << message;
    const std::string testDir = fs::weakly_canonical(STRATA_TEST_GLSL_DIR).string();
    EXPECT_TRUE(contains(message, testDir)) << message;
    EXPECT_TRUE(contains(message, fs::weakly_canonical(STRATA_GLSL_DIR).string())) << message;

    try {
        ShaderSearchPath::find("test/does_not_exist.comp");
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_TRUE(contains(error.what(), "not found (searched: ")) << error.what();
    }
    EXPECT_EQ(ShaderSearchPath::find("test/a.glsl"),
              fs::weakly_canonical(STRATA_TEST_GLSL_DIR) / "test/a.glsl");
}

TEST_F(ShaderSourceTest, EnvironmentDirectoryIsSearchedFirst) {
    const char* old = std::getenv("STRATA_GLSL_DIR");
    const std::string previous = old ? old : "";
    setenv("STRATA_GLSL_DIR", STRATA_TEST_GLSL_DIR, 1);
    const auto directories = ShaderSearchPath::directories();
    if (old)
        setenv("STRATA_GLSL_DIR", previous.c_str(), 1);
    else
        unsetenv("STRATA_GLSL_DIR");
    ASSERT_FALSE(directories.empty());
    EXPECT_EQ(directories.front(), fs::weakly_canonical(STRATA_TEST_GLSL_DIR));
    // Listed once although it was also added by the test.
    EXPECT_EQ(std::count(directories.begin(), directories.end(), directories.front()), 1);
    EXPECT_THROW(ShaderSearchPath::addDirectory("/no/such/dir"), Error);
}

TEST_F(ShaderSourceTest, BadDefinesAreRejected) {
    EXPECT_THROW(preprocessShader("test/defines.comp", {{"1ABC", "1"}}), Error);
    EXPECT_THROW(preprocessShader("test/defines.comp", {{"A", "1"}, {"A", "2"}}), Error);
    EXPECT_THROW(preprocessShader("test/defines.comp", {{"A", "1\n#define B 2"}}), Error);
}

TEST_F(ShaderSourceTest, MapLogUnderstandsDriverFormats) {
    const ShaderSource source = preprocessShader("test/include_once.comp");
    // Line numbers in driver logs count lines of the preprocessed text.
    std::size_t textLine = 0;
    {
        std::istringstream text(source.text);
        std::size_t number = 0;
        for (std::string line; std::getline(text, line);) {
            ++number;
            if (line.rfind("uint valueB()", 0) == 0)
                textLine = number;
        }
    }
    ASSERT_GT(textLine, 0u) << source.text;
    const std::string n = std::to_string(textLine);
    struct Row {
        std::string driver;
        std::string mapped;
    };
    const Row rows[] = {
        // Mesa
        {"0:" + n + "(12): error: `foo' undeclared",
         "glsl/test/b.glsl(4): error: `foo' undeclared"},
        // NVIDIA
        {"0(" + n + ") : error C1008: undefined variable \"foo\"",
         "glsl/test/b.glsl(4): error C1008: undefined variable \"foo\""},
        {"0(1) : warning C7050: \"x\" might be used before being initialized",
         "glsl/test/include_once.comp(1): warning C7050: \"x\" might be used before being "
         "initialized"},
        // AMD and others
        {"ERROR: 0:" + n + ": 'foo' : undeclared identifier",
         "glsl/test/b.glsl(4): error: 'foo' : undeclared identifier"},
        // Other source strings, lines past the end and other messages pass through.
        {"3(" + n + ") : error C0000: syntax error", "3(" + n + ") : error C0000: syntax error"},
        {"0:9999(1): error: x", "0:9999(1): error: x"},
        {"error: linking failed", "error: linking failed"},
        {"", ""},
    };
    for (const Row& row : rows)
        EXPECT_EQ(source.mapLog(row.driver), row.mapped) << row.driver;
    EXPECT_EQ(source.mapLog("0(1) : error C1: a\n0:" + n + "(3): error: b\n"),
              "glsl/test/include_once.comp(1): error C1: a\nglsl/test/b.glsl(4): error: b\n");
}

TEST_F(GlShaderTest, IncludeOnceCompilesAndRuns) {
    const Program program = Program::compute("test/include_once.comp");
    const auto values = runOnce(program, 2);
    EXPECT_EQ(values, (std::vector<std::uint32_t>{7u, 8u}));
    EXPECT_EQ(runOnce(Program::compute("test/cycle.comp"), 1), std::vector<std::uint32_t>{3u});
}

// A computed include compiles and runs: the included function is there.
TEST_F(GlShaderTest, ComputedIncludeCompilesAndRuns) {
    const Program program =
        Program::compute("test/computed_include.comp", {{"STRATA_PICK", "\"test/a.glsl\""}});
    program.use();
    EXPECT_EQ(runOnce(program, 1)[0], 7u);
}

TEST_F(GlShaderTest, DefinesReachTheShader) {
    const Program flagged = Program::compute(
        "test/defines.comp", {{"STRATA_TEST_VALUE", "123456u"}, {"STRATA_TEST_FLAG", ""}});
    EXPECT_EQ(runOnce(flagged, 2), (std::vector<std::uint32_t>{123456u, 1u}));
    const Program plain = Program::compute("test/defines.comp", {{"STRATA_TEST_VALUE", "42u"}});
    EXPECT_EQ(runOnce(plain, 2), (std::vector<std::uint32_t>{42u, 2u}));
}

TEST_F(GlShaderTest, ProgramCacheCompilesEachVariantOnce) {
    ProgramCache cache = ProgramCache::compute("test/defines.comp");
    const Program& a = cache.get({{"STRATA_TEST_VALUE", "7u"}});
    const Program& b = cache.get({{"STRATA_TEST_VALUE", "8u"}, {"STRATA_TEST_FLAG", ""}});
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(&cache.get({{"STRATA_TEST_VALUE", "7u"}}), &a);  // the same program, not a new one
    EXPECT_EQ(cache.size(), 2u);
    EXPECT_EQ(runOnce(a, 2), (std::vector<std::uint32_t>{7u, 2u}));
    EXPECT_EQ(runOnce(b, 2), (std::vector<std::uint32_t>{8u, 1u}));
}

TEST_F(GlShaderTest, EmptyProgramCacheSaysSo) {
    ProgramCache empty;
    try {
        empty.get({});
        FAIL() << "an empty cache compiled something";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "ProgramCache: no shader given");
    }
}

TEST_F(GlShaderTest, ProjectShadersAreOnTheDefaultPath) {
    EXPECT_NO_THROW(Program::compute("test/project_include.comp"));
}

// Against the real driver log: a wrong #line convention or a miscounted include shows up as an
// off-by-one here.
TEST_F(GlShaderTest, CompileErrorsPointAtTheOriginalFileAndLine) {
    struct Row {
        const char* path;
        std::vector<ShaderDefine> defines;
        const char* location;
    };
    const Row rows[] = {
        {"test/error_in_include.comp", {}, "glsl/test/broken.glsl(6)"},
        {"test/error_in_entry.comp",
         {{"STRATA_A", "1"}, {"STRATA_B", "2"}},
         "glsl/test/error_in_entry.comp(9)"},
        {"test/error_nested.comp", {}, "glsl/test/nested_outer.glsl(4)"},
    };
    for (const Row& row : rows) {
        const std::string message = compileError(row.path, row.defines);
        const std::string header = "shader '" + std::string(row.path) + "': compile failed:\n";
        EXPECT_EQ(message.rfind(header, 0), 0u) << message;
        // The first driver message must be the one at the deliberate error.
        const std::string firstLine =
            message.substr(header.size(), message.find('\n', header.size()) - header.size());
        EXPECT_EQ(firstLine.rfind(std::string(row.location) + ":", 0), 0u)
            << row.path << ": expected " << row.location << "\n"
            << message;
    }
}

TEST_F(GlShaderTest, MissingShaderFailsBeforeCompiling) {
    try {
        Program::graphics("test/fullscreen.vert", "test/missing.frag");
        FAIL() << "expected Error";
    } catch (const Error& error) {
        EXPECT_TRUE(contains(error.what(), "shader 'test/missing.frag' not found (searched: "))
            << error.what();
    }
}

TEST_F(GlShaderTest, ProgramsMoveAndCacheUniforms) {
    Program program = Program::graphics("test/fullscreen.vert", "test/solid.frag");
    EXPECT_EQ(program.name(), "test/fullscreen.vert + test/solid.frag");
    const GLint location = program.uniformLocation("color");
    EXPECT_GE(location, 0);
    EXPECT_EQ(program.uniformLocation("color"), location);
    EXPECT_EQ(program.uniformLocation("absent"), -1);
    const GLuint id = program.id();
    Program moved = std::move(program);
    EXPECT_EQ(moved.id(), id);
    EXPECT_EQ(program.id(), 0u);  // NOLINT(bugprone-use-after-move): moved-from is empty
    EXPECT_TRUE(glIsProgram(id));
    moved = Program();
    EXPECT_FALSE(glIsProgram(id));
}

}  // namespace
}  // namespace strata::gl
