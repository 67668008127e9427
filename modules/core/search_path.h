#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace strata {

// Where data files named in a workspace are looked for, in order: the workspace's folder, the
// project's data/ folder, then each folder of the STRATA_DATA environment variable (separated
// by ':'). Absolute paths are used as they are.
class SearchPath {
public:
    SearchPath();

    void setWorkspaceDirectory(std::filesystem::path directory);
    const std::filesystem::path& workspaceDirectory() const { return workspaceDirectory_; }
    std::vector<std::filesystem::path> directories() const;

    // Confined (the editor's networks): resolve() opens only what contains() allows; everything
    // else is refused. Off by default: a workspace run from the command line names what its user
    // chose.
    void setConfined(bool confined) { confined_ = confined; }
    bool confined() const { return confined_; }

    // Whether `file` (absolute, or relative to one of directories()) names a place inside one
    // of directories() once symbolic links and '..' are resolved — judged on the file resolve()
    // would open when it exists (the first folder that has it), else on every place it could
    // appear. What an editor may let a user read; the rule confined resolve() holds.
    bool contains(const std::string& file) const;

    // The first existing regular file; throws Error "<who>: file 'x' not found (searched: ...)",
    // and when confined "<who>: 'x' leads outside the data search path ..." for one outside.
    std::filesystem::path resolve(const std::string& file, const std::string& who) const;

    // The project's data folder (compiled in; STRATA_PROJECT_DATA overrides it).
    static std::filesystem::path projectDataDirectory();

private:
    std::filesystem::path workspaceDirectory_;
    bool confined_ = false;
};

// Whether `file` lies inside `folder` (at any depth) once both are made canonical, symbolic
// links followed, so a link cannot lead out; false when either cannot be resolved.
bool isWithinFolder(const std::filesystem::path& file, const std::filesystem::path& folder);

}  // namespace strata
