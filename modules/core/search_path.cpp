#include "search_path.h"

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include "error.h"
#include "install_paths.h"

namespace strata {

namespace fs = std::filesystem;

SearchPath::SearchPath() = default;

void SearchPath::setWorkspaceDirectory(fs::path directory) {
    workspaceDirectory_ = std::move(directory);
}

fs::path SearchPath::projectDataDirectory() {
    if (const char* env = std::getenv("STRATA_PROJECT_DATA"); env && *env)
        return env;
    return strataPaths().data;
}

std::vector<fs::path> SearchPath::directories() const {
    std::vector<fs::path> dirs;
    if (!workspaceDirectory_.empty())
        dirs.push_back(workspaceDirectory_);
    dirs.push_back(projectDataDirectory());
    if (const char* env = std::getenv("STRATA_DATA"); env && *env) {
        std::stringstream list(env);
        std::string dir;
        while (std::getline(list, dir, ':')) {
            if (!dir.empty())
                dirs.emplace_back(dir);
        }
    }
    return dirs;
}

bool isWithinFolder(const fs::path& file, const fs::path& folder) {
    std::error_code ec;
    const fs::path canonicalFolder = fs::weakly_canonical(folder, ec);
    if (ec)
        return false;
    const fs::path relative = fs::weakly_canonical(file, ec).lexically_relative(canonicalFolder);
    return !ec && !relative.empty() && *relative.begin() != "..";
}

namespace {

// Whether `candidate` lies inside one of `folders`, links and '..' resolved.
bool insideAny(const fs::path& candidate, const std::vector<fs::path>& folders) {
    return std::any_of(folders.begin(), folders.end(),
                       [&](const fs::path& folder) { return isWithinFolder(candidate, folder); });
}

}  // namespace

bool SearchPath::contains(const std::string& file) const {
    const auto folders = directories();
    const fs::path path(file);
    if (path.is_absolute())
        return insideAny(path, folders);
    // The file resolve() would open decides (the first folder that has it); a name that exists
    // nowhere yet must stay inside wherever it could later appear.
    std::error_code ec;
    for (const auto& folder : folders) {
        const fs::path candidate = folder / path;
        if (fs::is_regular_file(candidate, ec))
            return insideAny(candidate, folders);
    }
    return !folders.empty() && std::all_of(folders.begin(), folders.end(), [&](const fs::path& f) {
        return insideAny(f / path, folders);
    });
}

fs::path SearchPath::resolve(const std::string& file, const std::string& who) const {
    std::error_code ec;
    const fs::path path(file);
    const auto folders = directories();
    // Confined: the file found must lie inside the search path (what contains() judges).
    const auto checkInside = [&](const fs::path& found) {
        if (!confined_ || insideAny(found, folders))
            return;
        std::vector<std::string> listed;
        for (const auto& dir : folders)
            listed.push_back(dir.string());
        throw Error(who + ": '" + file +
                    "' leads outside the data search path (a symbolic link or '..'; searched: " +
                    joinList(listed) + "); only files inside it are read here");
    };
    if (path.is_absolute()) {
        checkInside(path);
        if (fs::is_regular_file(path, ec))
            return path;
        if (fs::exists(path, ec))
            throw Error(who + ": '" + file + "' is not a regular file");
        throw Error(who + ": file '" + file + "' not found");
    }
    std::vector<std::string> searched;
    for (const auto& dir : folders) {
        const fs::path candidate = dir / path;
        if (fs::is_regular_file(candidate, ec)) {
            checkInside(candidate);
            return candidate.lexically_normal();
        }
        searched.push_back(dir.string());
    }
    throw Error(who + ": file '" + file + "' not found (searched: " + joinList(searched) + ")");
}

}  // namespace strata
