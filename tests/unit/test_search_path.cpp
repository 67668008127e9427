// SearchPath's containment rule (core/search_path.h): the file a name would be read from must lie
// inside a folder of the search path once symbolic links and '..' are resolved; confined,
// resolve() holds the same rule (the editor's networks).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/search_path.h"

namespace strata {
namespace {

namespace fs = std::filesystem;

class SearchPathTest : public ::testing::Test {
protected:
    void SetUp() override {
        root = fs::temp_directory_path() /
               ("strata_search_path_" +
                std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
        fs::remove_all(root);
        // root/ws (the workspace's folder), root/proj/data (the project data), and root/data: a
        // folder next to the workspace's, in neither.
        for (const char* dir : {"ws", "proj/data", "data", "elsewhere"})
            fs::create_directories(root / dir);
        for (const char* f : {"ws/in.vtp", "proj/data/x.vtp", "data/x.vtp", "elsewhere/secret.vtp"})
            std::ofstream(root / f) << "x";
        fs::create_symlink(root / "elsewhere" / "secret.vtp", root / "ws" / "out_link.vtp");
        fs::create_symlink(root / "ws" / "in.vtp", root / "ws" / "in_link.vtp");
        const char* old = std::getenv("STRATA_PROJECT_DATA");
        previous = old ? old : "";
        setenv("STRATA_PROJECT_DATA", (root / "proj" / "data").c_str(), 1);
        unsetenv("STRATA_DATA");
        path.setWorkspaceDirectory(root / "ws");
    }
    void TearDown() override {
        if (previous.empty())
            unsetenv("STRATA_PROJECT_DATA");
        else
            setenv("STRATA_PROJECT_DATA", previous.c_str(), 1);
        fs::remove_all(root);
    }

    fs::path root;
    std::string previous;
    SearchPath path;
};

TEST_F(SearchPathTest, ContainsJudgesTheFileThatWouldBeRead) {
    EXPECT_TRUE(path.contains("in.vtp"));
    EXPECT_TRUE(path.contains("x.vtp"));          // in the project data
    EXPECT_TRUE(path.contains("in_link.vtp"));    // a link that stays inside
    EXPECT_FALSE(path.contains("out_link.vtp"));  // a link that leads out
    // Found first next to the workspace's folder (root/data), though the same name from the
    // project data would stay inside: what resolve() opens decides.
    EXPECT_FALSE(path.contains("../data/x.vtp"));
    EXPECT_FALSE(path.contains((root / "elsewhere" / "secret.vtp").string()));
    EXPECT_TRUE(path.contains((root / "ws" / "in.vtp").string()));
    EXPECT_FALSE(path.contains("../elsewhere/none_yet.vtp"));  // not there yet, still outside
    EXPECT_TRUE(path.contains("none_yet.vtp"));
    // A workspace folder beside the project data (workspaces/ and data/ of the project): its
    // "../data/x.vtp" is the project data's file, inside the search path.
    fs::create_directories(root / "proj" / "ws");
    path.setWorkspaceDirectory(root / "proj" / "ws");
    EXPECT_TRUE(path.contains("../data/x.vtp"));
    path.setConfined(true);
    EXPECT_EQ(path.resolve("../data/x.vtp", "test"), root / "proj" / "data" / "x.vtp");
}

TEST_F(SearchPathTest, ConfinedResolveRefusesWhatLeadsOut) {
    // Unconfined (the command line): what the user named is read.
    EXPECT_EQ(path.resolve("../data/x.vtp", "test"), (root / "data" / "x.vtp").lexically_normal());
    EXPECT_NO_THROW(path.resolve("out_link.vtp", "test"));
    path.setConfined(true);
    for (const std::string& name : {std::string("../data/x.vtp"), std::string("out_link.vtp"),
                                    (root / "elsewhere" / "secret.vtp").string()}) {
        try {
            path.resolve(name, "MeshSource");
            ADD_FAILURE() << name << " was resolved";
        } catch (const Error& e) {
            EXPECT_EQ(std::string(e.what()).rfind(
                          "MeshSource: '" + name + "' leads outside the data search path", 0),
                      0u)
                << e.what();
        }
    }
    EXPECT_EQ(path.resolve("in_link.vtp", "test"), root / "ws" / "in_link.vtp");
    EXPECT_EQ(path.resolve("x.vtp", "test"), root / "proj" / "data" / "x.vtp");
}

}  // namespace
}  // namespace strata
