// Plugin modules (issue 12): the loader (hybrid/module_loader.h) on the test modules built
// beside this test (CMakeLists.txt), the factory's record of which module a processor came
// from, and `strata --module` / STRATA_MODULE_PATH on the command line.

#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "cli_support.h"
#include "core/error.h"
#include "core/json_format.h"
#include "core/processor_factory.h"
#include "core/version.h"
#include "hybrid/hybrid_module.h"
#include "hybrid/module_loader.h"
#include "io/image_io.h"

namespace {

namespace fs = std::filesystem;
using strata::Error;
using strata::LoadedModule;
using strata::ProcessorFactory;
using strata::test::runStrata;

const fs::path kGood = PLUGIN_TEST_GOOD_DIR;
const fs::path kBad = PLUGIN_TEST_BAD_DIR;
const fs::path kPluginTest = kGood / "plugin_test.so";
const fs::path kPluginTestExtra = kGood / "plugin_test_extra.so";

ProcessorFactory builtIn() {
    ProcessorFactory factory;
    strata::registerHybridModule(factory);
    return factory;
}

// The message loadModule throws for `file`, or "" when it loads.
std::string loadError(const fs::path& file, ProcessorFactory& factory) {
    try {
        strata::loadModule(file, factory);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

// A fresh folder per test, removed afterwards.
class ModuleFolder : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("strata_modules_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    fs::path dir_;
};

TEST(ProcessorFactoryModules, RecordsTheModuleOfEachType) {
    const ProcessorFactory factory = builtIn();
    EXPECT_EQ(factory.module("MeshSource"), "hybrid");
    EXPECT_EQ(factory.modules(), std::vector<std::string>{"hybrid"});
    EXPECT_EQ(factory.describe("MeshSource")["module"], "hybrid");
}

TEST(ProcessorFactoryModules, ATakenTypeNamesBothModules) {
    ProcessorFactory factory = builtIn();
    ProcessorFactory other;
    other.registerProcessor(
        {"MeshSource", "Mesh Source", "Test", ""}, [](const std::string&) { return nullptr; },
        "mine");
    other.registerProcessor(
        {"AAAFirst", "First", "Test", ""}, [](const std::string&) { return nullptr; }, "mine");
    try {
        factory.add(other);
        FAIL() << "a taken type was added";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "ProcessorFactory: processor type 'MeshSource' of module 'mine' is already "
                     "registered by module 'hybrid'");
    }
    // Nothing of `other` went in, not even the type that was free.
    EXPECT_FALSE(factory.has("AAAFirst"));
}

TEST(ProcessorFactoryModules, AnUnknownTypeHintsAtModules) {
    const ProcessorFactory factory = builtIn();
    try {
        factory.info("VolumeSlice");
        FAIL();
    } catch (const Error& e) {
        // VolumeSlice (the example module's) resembles a built-in name: both hints.
        EXPECT_STREQ(e.what(),
                     "unknown processor type 'VolumeSlice' (did you mean: VolumeSource?) (is its "
                     "module loaded? --module FILE or STRATA_MODULE_PATH)");
    }
}

TEST(ModuleLoader, AddsTheModulesProcessorsUnderItsName) {
    ProcessorFactory factory = builtIn();
    const LoadedModule m = strata::loadModule(kPluginTest, factory);
    EXPECT_EQ(m.name, "plugin_test");
    EXPECT_EQ(m.file, fs::canonical(kPluginTest));
    EXPECT_EQ(m.strataVersion, STRATA_VERSION_STRING);
    EXPECT_EQ(m.processors, (std::vector<std::string>{"TestFill", "TestLevelSource"}));
    EXPECT_EQ(factory.module("TestFill"), "plugin_test");
    EXPECT_EQ(factory.module("TestLevelSource"), "plugin_test");
    EXPECT_EQ(factory.module("MeshSource"), "hybrid");
    EXPECT_EQ(factory.modules(), (std::vector<std::string>{"hybrid", "plugin_test"}));
    // Its processors are made by the module's code, with their ports and properties.
    const strata::Json d = factory.describe("TestFill");
    EXPECT_EQ(d["module"], "plugin_test");
    EXPECT_EQ(d["inports"][0]["type"], "TestLevel");
    EXPECT_EQ(d["outports"][0]["type"], "Image");
}

TEST(ModuleLoader, LoadingAgainIsHarmlessAndRegistersOncePerProcess) {
    ProcessorFactory first = builtIn();
    strata::loadModule(kPluginTest, first);
    strata::loadModule(kPluginTest, first);
    // The same file by another path.
    strata::loadModule(kGood / ".." / "good" / "plugin_test.so", first);
    ProcessorFactory second = builtIn();
    strata::loadModule(kPluginTest, second);
    EXPECT_TRUE(second.has("TestFill"));
    EXPECT_EQ(first.types(), second.types());

    std::size_t copies = 0;
    for (const LoadedModule& m : strata::loadedModules())
        copies += m.name == "plugin_test" ? 1 : 0;
    EXPECT_EQ(copies, 1u);
    void* handle = dlopen(fs::canonical(kPluginTest).c_str(), RTLD_NOW | RTLD_NOLOAD);
    ASSERT_NE(handle, nullptr) << "the module is not loaded";
    auto registrations = reinterpret_cast<int (*)()>(dlsym(handle, "plugin_test_registrations"));
    ASSERT_NE(registrations, nullptr);
    EXPECT_EQ(registrations(), 1);
    dlclose(handle);  // the reference RTLD_NOLOAD took; the loader's stays
}

struct BadModule {
    const char* name;
    fs::path file;
    // The message after "<canonical file>: "; {file} stands for the file as given.
    std::string message;
};

class ModuleLoaderRefuses : public ModuleFolder, public ::testing::WithParamInterface<BadModule> {};

TEST_P(ModuleLoaderRefuses, WithAOneLineMessageNamingTheFile) {
    const BadModule& bad = GetParam();
    fs::path file = bad.file;
    if (file.filename() == "not_elf.so") {
        file = dir_ / "not_elf.so";
        // Longer than an ELF header, so that the loader reads a header and rejects it.
        std::ofstream out(file);
        for (int i = 0; i < 10; ++i)
            out << "this is not a shared library\n";
    }
    ProcessorFactory factory = builtIn();
    const std::vector<std::string> before = factory.types();
    const std::string message = loadError(file, factory);
    std::error_code ec;
    const fs::path shown = fs::exists(file, ec) ? fs::canonical(file) : file;
    EXPECT_EQ(message, shown.string() + ": " + bad.message);
    EXPECT_EQ(message.find('\n'), std::string::npos);
    EXPECT_EQ(factory.types(), before) << "a refused module added processors";
    // Refused again, the same way.
    EXPECT_EQ(loadError(file, factory), message);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ModuleLoaderRefuses,
    ::testing::Values(
        BadModule{"Missing", kBad / "nothing_here.so", "module file not found"},
        BadModule{"Folder", kGood,
                  "is a folder, not a module file (STRATA_MODULE_PATH takes folders)"},
        BadModule{"NotASharedLibrary", "not_elf.so", "cannot load: invalid ELF header"},
        BadModule{"NoEntryPoint", kBad / "plugin_test_bad_no_entry.so",
                  "not a Strata module (no strata_module_info; declare one with STRATA_MODULE)"},
        BadModule{"OtherVersion", kBad / "plugin_test_bad_version.so",
                  "built against Strata 0.0.9; this is Strata " STRATA_VERSION_STRING
                  " — rebuild it against " STRATA_VERSION_STRING},
        BadModule{"OtherCxxLibrary", kBad / "plugin_test_bad_abi.so",
                  "built for the C++ library 'libc++ (test)'; this Strata uses '" STRATA_ABI_TAG
                  "' — rebuild it with the same standard library and mode"},
        BadModule{"OtherInfoLayout", kBad / "plugin_test_bad_layout.so",
                  "module info layout 99; this Strata reads layout 1 — rebuild it with "
                  "STRATA_MODULE from Strata " STRATA_VERSION_STRING},
        BadModule{"InvalidName", kBad / "plugin_test_bad_name.so",
                  "module name 'plugin test' is not valid (letters, digits, '_' and '-' only, "
                  "not empty)"},
        BadModule{"ReservedName", kBad / "plugin_test_bad_reserved.so",
                  "module name 'hybrid' is reserved (the built-in processors and a program's "
                  "own)"},
        BadModule{"RegistrationThrows", kBad / "plugin_test_bad_throws.so",
                  "module 'plugin_test_throws' failed to register: plugin_test_throws: its "
                  "licence file is missing"},
        BadModule{"TypeOfABuiltInProcessor", kBad / "plugin_test_builtin_clash.so",
                  "ProcessorFactory: processor type 'MeshSource' of module "
                  "'plugin_test_builtin_clash' is already registered by module 'hybrid'"}),
    [](const auto& test) { return std::string(test.param.name); });

TEST(ModuleLoader, ATypeOfAnotherModuleNamesBoth) {
    ProcessorFactory factory = builtIn();
    strata::loadModule(kPluginTest, factory);
    const fs::path clash = fs::canonical(kBad / "plugin_test_clash.so");
    EXPECT_EQ(loadError(clash, factory),
              clash.string() +
                  ": ProcessorFactory: processor type 'TestLevelSource' of module "
                  "'plugin_test_clash' is already registered by module 'plugin_test'");
    // Without plugin_test the clashing module loads.
    ProcessorFactory alone = builtIn();
    EXPECT_EQ(loadError(clash, alone), "");
    EXPECT_EQ(alone.module("TestLevelSource"), "plugin_test_clash");
}

TEST_F(ModuleFolder, TwoFilesOfOneModuleNameAreRefused) {
    ProcessorFactory factory = builtIn();
    strata::loadModule(kPluginTest, factory);
    const fs::path copy = dir_ / "copy_of_plugin_test.so";
    fs::copy_file(kPluginTest, copy);
    EXPECT_EQ(loadError(copy, factory), fs::canonical(copy).string() +
                                            ": module 'plugin_test' is already loaded from " +
                                            fs::canonical(kPluginTest).string());
}

TEST(ModuleLoader, APathListLoadsFilesAndFoldersInNameOrder) {
    ProcessorFactory factory = builtIn();
    const std::vector<LoadedModule> loaded =
        strata::loadModules("::" + kGood.string() + ":" + kPluginTest.string(), factory, "test");
    ASSERT_EQ(loaded.size(), 3u);
    EXPECT_EQ(loaded[0].name, "plugin_test");
    EXPECT_EQ(loaded[1].name, "plugin_test_extra");
    EXPECT_EQ(loaded[2].name, "plugin_test");  // listed twice, loaded once
    EXPECT_EQ(factory.module("TestLevelScale"), "plugin_test_extra");
    try {
        strata::loadModules(kGood.string() + ":/no/such/folder", factory, "STRATA_MODULE_PATH");
        FAIL();
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "STRATA_MODULE_PATH: '/no/such/folder': no such file or folder");
    }
}

// ---- The command line ----

class ModuleCli : public ModuleFolder {
protected:
    std::string workspace() const {
        return std::string(PLUGIN_TEST_SOURCE_DIR) + "/plugin_test.json";
    }
    std::string modules() const {
        return "--module " + kPluginTest.string() + " --module " + kPluginTestExtra.string();
    }
    // Checks ramp.exr against TestFill's formula with the workspace's level 0.8 x 0.5.
    void expectRamp() const {
        const strata::Image image = strata::readImage((dir_ / "ramp.exr").string());
        ASSERT_EQ(image.width, 8);
        ASSERT_EQ(image.height, 4);
        const float level = static_cast<float>(0.8 * 0.5);
        for (int y = 0; y < 4; ++y) {
            for (int x = 0; x < 8; ++x) {
                // The shader's float arithmetic; EXR stores floats exactly.
                const glm::vec4 expected(level * float(x + 1) / 8.0f, level * float(y + 1) / 4.0f,
                                         level, 1.0f);
                ASSERT_NEAR(image.at(x, y).r, expected.r, 1e-6f) << "pixel " << x << "," << y;
                ASSERT_NEAR(image.at(x, y).g, expected.g, 1e-6f) << "pixel " << x << "," << y;
                ASSERT_NEAR(image.at(x, y).b, expected.b, 1e-6f) << "pixel " << x << "," << y;
                ASSERT_EQ(image.at(x, y).a, 1.0f) << "pixel " << x << "," << y;
            }
        }
    }
};

TEST_F(ModuleCli, RunsAWorkspaceOfTwoModulesAndBuiltInProcessors) {
    const auto r = runStrata("run " + workspace() + " " + modules() + " --output " + dir_.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    expectRamp();
}

TEST_F(ModuleCli, ModulesFromTheEnvironmentAndBeforeTheCommand) {
    // A folder on STRATA_MODULE_PATH, and --module before the command's name (a module already
    // loaded from the folder: harmless).
    const auto r = runStrata(
        "--module " + kPluginTest.string() + " run " + workspace() + " --output " + dir_.string(),
        "STRATA_MODULE_PATH=" + kGood.string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    expectRamp();
}

// A plugin's view and writer (plugin_test_roles: TestView, TestTextWriter), whose properties
// have names of their own, get what the command line gives the shipped FragmentCollector and
// ImageWriter, through their roles: --size, --orbit with --frames, --sweep, --interactive and
// --fit.
TEST_F(ModuleCli, APluginsViewAndWriterGetTheFrontDoorsOptionsThroughTheirRoles) {
    const fs::path workspace = dir_ / "roles.json";
    std::ofstream(workspace) << R"({"strata": 1, "processors": [
        {"id": "view", "type": "TestView", "properties": {"resolution": [8, 6],
         "eye": {"from": [3, 0, 0], "to": [0, 0, 0], "up": [0, 0, 1]}}},
        {"id": "text", "type": "TestTextWriter"}],
      "connections": [["view.image", "text.image"]]})";
    const std::string run = "run " + workspace.string() + " --module " PLUGIN_TEST_ROLES +
                            " --output " + (dir_ / "out").string();
    const auto line = [&](const std::string& name) {
        std::ifstream in(dir_ / "out" / name);
        std::string text;
        std::getline(in, text);
        return text;
    };
    // The eye at +x: azimuth 0 turns; four orbit frames turn it by a quarter each; frames 1
    // and 2 only; each tint of the sweep in a file of its own.
    auto r = runStrata(run + " --size 20x10 --orbit 4 --frames 1:3 --sweep view.tint=0.25,0.75");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(line("text_0001_view.tint=0.25.txt"), "20x10 0.2500 0.2500 0.0000");
    EXPECT_EQ(line("text_0001_view.tint=0.75.txt"), "20x10 0.2500 0.7500 0.0000");
    EXPECT_EQ(line("text_0002_view.tint=0.25.txt"), "20x10 0.5000 0.2500 0.0000");
    EXPECT_EQ(line("text_0002_view.tint=0.75.txt"), "20x10 0.5000 0.7500 0.0000");
    EXPECT_FALSE(fs::exists(dir_ / "out" / "text_0000_view.tint=0.25.txt"));
    EXPECT_FALSE(fs::exists(dir_ / "out" / "text_0003_view.tint=0.25.txt"));
    EXPECT_NE(r.output.find("wrote " + (dir_ / "out" / "text_0002_view.tint=0.75.txt").string()),
              std::string::npos)
        << r.output;
    // --interactive: the camera moves (blue 1) in every frame.
    r = runStrata(run + " --orbit 2 --interactive");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(line("text_0001.txt"), "8x6 0.5000 0.5000 1.0000");
    // --fit turns the view's own framing on; a single run writes the unnumbered file.
    r = runStrata(run + " --fit --size 3x2 --stats " + (dir_ / "stats.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_EQ(line("text.txt"), "3x2 0.0000 0.5000 0.0000");
    std::ifstream statsFile(dir_ / "stats.json");
    const strata::Json stats = strata::Json::parse(statsFile);
    bool framed = false;
    for (const strata::Json& record : stats["run"]["ran"]) {
        if (record["id"] == "view") {
            EXPECT_DOUBLE_EQ(record["statistics"]["eyeDistance"].get<double>(), 10.0);
            framed = true;
        }
    }
    EXPECT_TRUE(framed) << stats.dump();
}

// A plugin's volume format (plugin_test_roles: .tvol) is read by the built-in VolumeSource:
// here written back out by VolumeWriter as raw NRRD, every value; a hostile header fails as the
// built-in text formats do, naming the file and line; without the module the extension is
// unknown, and the message lists the formats that are.
TEST_F(ModuleCli, APluginsVolumeFormatIsReadByVolumeSource) {
    std::ofstream(dir_ / "cube.tvol") << "tvol 2 2 3\n0 1 2 3\n4 5 6 7\n8 9 10 11\n";
    std::ofstream(dir_ / "huge.tvol") << "tvol 1000 1000 1000\n1 2 3\n";
    const auto workspace = [&](const std::string& file) {
        const fs::path path = dir_ / (file + ".json");
        std::ofstream(path) << R"({"strata": 1, "processors": [
            {"id": "cube", "type": "VolumeSource", "properties": {"file": ")" +
                                   (dir_ / file).string() + R"("}},
            {"id": "copy", "type": "VolumeWriter", "properties": {"file": "copy.nrrd"}}],
          "connections": [["cube.volume", "copy.volume"]]})";
        return path.string();
    };
    const std::string module = " --module " PLUGIN_TEST_ROLES " --output " + dir_.string();
    auto r = runStrata("run " + workspace("cube.tvol") + module);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(dir_ / "copy.nrrd", std::ios::binary);
    const std::string nrrd((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(nrrd.find("sizes: 2 2 3\n"), std::string::npos) << nrrd;
    const std::size_t body = nrrd.find("\n\n");
    ASSERT_NE(body, std::string::npos);
    ASSERT_EQ(nrrd.size() - (body + 2), 12 * sizeof(float));
    for (int i = 0; i < 12; ++i) {
        float v = 0;
        std::memcpy(&v, nrrd.data() + body + 2 + i * sizeof(float), sizeof v);
        EXPECT_EQ(v, float(i)) << "voxel " << i;
    }
    r = runStrata("run " + workspace("huge.tvol") + module);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(
        r.output.find("(VolumeSource) failed: VolumeSource: '" + (dir_ / "huge.tvol").string() +
                      "': line 2: the file ends after 3 of 1000000000 values"),
        std::string::npos)
        << r.output;
    r = runStrata("run " + workspace("cube.tvol") + " --output " + dir_.string(),
                  "STRATA_MODULE_PATH=");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("unsupported file type '.tvol' (supported: .vtk"), std::string::npos)
        << r.output;
}

// A plugin's mesh formats (plugin_test_roles: .tmesh, read and written): MeshSource reads it and
// MeshWriter writes it back, every corner; MeshSource's and MeshWriter's extension lists name
// it; a hostile header fails naming the file and line.
TEST_F(ModuleCli, APluginsMeshFormatIsReadByMeshSourceAndWrittenByMeshWriter) {
    const std::string triangles = "tmesh 2\n0 0 0 1 0 0 0 1 0\n0 0 1 1 0 1 0.5 1 1\n";
    std::ofstream(dir_ / "two.tmesh") << triangles;
    std::ofstream(dir_ / "huge.tmesh") << "tmesh 1000000\n1 2 3\n";
    const auto workspace = [&](const std::string& file) {
        const fs::path path = dir_ / (file + ".json");
        std::ofstream(path) << R"({"strata": 1, "processors": [
            {"id": "two", "type": "MeshSource", "properties": {"file": ")" +
                                   (dir_ / file).string() + R"("}},
            {"id": "copy", "type": "MeshWriter", "properties": {"file": "copy.tmesh"}}],
          "connections": [["two.mesh", "copy.mesh"]]})";
        return path.string();
    };
    const std::string module = " --module " PLUGIN_TEST_ROLES " --output " + dir_.string();
    auto r = runStrata("run " + workspace("two.tmesh") + module);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    std::ifstream in(dir_ / "copy.tmesh");
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>()),
              triangles);
    r = runStrata("info --json --module " PLUGIN_TEST_ROLES);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    for (const strata::Json& p : strata::Json::parse(r.output)["processors"]) {
        for (const strata::Json& property : p["properties"]) {
            if (p["type"] == "MeshSource" && property["identifier"] == "file") {
                EXPECT_NE(std::find(property["extensions"].begin(), property["extensions"].end(),
                                    ".tmesh"),
                          property["extensions"].end());
            }
            if (p["type"] == "MeshWriter" && property["identifier"] == "file") {
                EXPECT_NE(property["help"].get<std::string>().find(".tmesh"), std::string::npos)
                    << property["help"];
            }
        }
    }
    r = runStrata("run " + workspace("huge.tmesh") + module);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.output.find("(MeshSource) failed: MeshSource: '" + (dir_ / "huge.tmesh").string() +
                            "': line 2: the file ends after 3 of 9000000 values"),
              std::string::npos)
        << r.output;
}

TEST_F(ModuleCli, WithoutTheModuleTheWorkspaceSaysWhatIsMissing) {
    const auto r = runStrata("validate " + workspace(), "STRATA_MODULE_PATH=");
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_EQ(r.output, "strata: error: " + workspace() +
                            ": processors.source.type: unknown processor type 'TestLevelSource' "
                            "(is its module loaded? --module FILE or STRATA_MODULE_PATH)\n");
}

TEST_F(ModuleCli, ABadModuleIsAOneLineErrorForEveryCommand) {
    const fs::path old = fs::canonical(kBad / "plugin_test_bad_version.so");
    for (const std::string& command :
         std::vector<std::string>{"info", "info --json", "info --markdown",
                                  "validate " + workspace(), "run " + workspace()}) {
        const auto r = runStrata(command + " --module " + old.string());
        EXPECT_EQ(r.exitCode, 1) << command;
        EXPECT_EQ(r.output,
                  "strata: error: " + old.string() +
                      ": built against Strata 0.0.9; this is Strata " STRATA_VERSION_STRING
                      " — rebuild it against " STRATA_VERSION_STRING "\n")
            << command;
    }
    const auto env = runStrata("info", "STRATA_MODULE_PATH=" + kBad.string());
    EXPECT_EQ(env.exitCode, 1);
    EXPECT_EQ(std::count(env.output.begin(), env.output.end(), '\n'), 1) << env.output;
    const auto empty = runStrata("info --module ''");
    EXPECT_EQ(empty.exitCode, 2) << empty.output;
}

TEST_F(ModuleCli, InfoShowsEachProcessorsModule) {
    const auto text = runStrata("info " + modules());
    ASSERT_EQ(text.exitCode, 0) << text.output;
    EXPECT_NE(text.output.find("\n  plugin_test  " + fs::canonical(kPluginTest).string() +
                               " (2 processors)\n"),
              std::string::npos)
        << text.output;
    EXPECT_NE(text.output.find("\n  hybrid  built in ("), std::string::npos) << text.output;
    EXPECT_NE(text.output.find("\n  TestFill (Test, module plugin_test)\n"), std::string::npos);
    EXPECT_NE(text.output.find("\n  TestLevelScale (Test, module plugin_test_extra)\n"),
              std::string::npos);
    EXPECT_NE(text.output.find("\n  MeshSource (Data Input, module hybrid)\n"), std::string::npos)
        << text.output;

    const auto json = runStrata("info --json " + modules());
    ASSERT_EQ(json.exitCode, 0) << json.output;
    const strata::Json j = strata::Json::parse(json.output);
    ASSERT_EQ(j["modules"].size(), 3u);
    EXPECT_EQ(j["modules"][0]["name"], "hybrid");
    EXPECT_EQ(j["modules"][1]["name"], "plugin_test");
    EXPECT_EQ(j["modules"][1]["file"], fs::canonical(kPluginTest).string());
    EXPECT_EQ(j["modules"][1]["strataVersion"], STRATA_VERSION_STRING);
    EXPECT_EQ(j["modules"][2]["processors"], strata::Json::array({"TestLevelScale"}));
    for (const auto& p : j["processors"]) {
        if (p["type"] == "TestLevelSource") {
            EXPECT_EQ(p["module"], "plugin_test");
        }
    }

    const auto markdown = runStrata("info --markdown " + modules());
    ASSERT_EQ(markdown.exitCode, 0) << markdown.output;
    EXPECT_NE(markdown.output.find("## TestFill\n\n*Test*, module `plugin_test` — "),
              std::string::npos)
        << markdown.output;
}

}  // namespace
