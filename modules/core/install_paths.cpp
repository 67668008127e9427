#include "core/install_paths.h"
#include "core/search_path.h"

#include <dlfcn.h>

#include <system_error>
#include <utility>

#ifndef STRATA_SOURCE_DIR
#error "STRATA_SOURCE_DIR must name the source tree"
#endif
#ifndef STRATA_BINARY_DIR
#error "STRATA_BINARY_DIR must name the build tree"
#endif
#ifndef STRATA_INSTALL_DATADIR
#error "STRATA_INSTALL_DATADIR must name <prefix>/share/strata"
#endif
#ifndef STRATA_BINDIR_TO_DATADIR
#error "STRATA_BINDIR_TO_DATADIR must lead from <prefix>/bin to <prefix>/share/strata"
#endif
#ifndef STRATA_LIBDIR_TO_DATADIR
#error "STRATA_LIBDIR_TO_DATADIR must lead from <prefix>/lib to <prefix>/share/strata"
#endif

namespace strata {
namespace {

namespace fs = std::filesystem;

// The running program's file (Linux: /proc/self/exe); empty if it cannot be read.
fs::path runningProgram() {
    std::error_code ec;
    fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    return ec ? fs::path() : exe;
}

// The file that holds this code: libstrata_core.so wherever it was loaded from (by the strata
// command, by a program of its own, by Python); empty if the loader cannot say.
fs::path thisLibrary() {
    Dl_info info{};
    if (dladdr(reinterpret_cast<const void*>(&strataPaths), &info) == 0 || !info.dli_fname)
        return {};
    std::error_code ec;
    fs::path library = fs::canonical(info.dli_fname, ec);
    return ec ? fs::path() : library;
}

StrataPaths installedAt(const fs::path& share) {
    return {share / "glsl", share / "data", share / "workspaces", share / "editor", true};
}

StrataPaths find() {
    const fs::path source(STRATA_SOURCE_DIR);
    const StrataPaths sourceTree{source / "glsl", source / "data", source / "workspaces",
                                 source / "apps" / "editor" / "web", false};
    const fs::path library = thisLibrary();
    const fs::path exe = runningProgram();
    std::error_code ec;
    for (const fs::path& file : {library, exe})
        if (!file.empty() && isWithinFolder(file, STRATA_BINARY_DIR) &&
            fs::is_directory(sourceTree.glsl, ec))
            return sourceTree;
    // <prefix>/lib/libstrata_core.so, then <prefix>/bin/strata (a static build).
    const std::pair<fs::path, const char*> relative[] = {{library, STRATA_LIBDIR_TO_DATADIR},
                                                         {exe, STRATA_BINDIR_TO_DATADIR}};
    for (const auto& [file, toData] : relative) {
        if (file.empty())
            continue;
        const fs::path share = (file.parent_path() / toData).lexically_normal();
        if (fs::is_directory(share / "glsl", ec))
            return installedAt(share);
    }
    if (fs::is_directory(fs::path(STRATA_INSTALL_DATADIR) / "glsl", ec))
        return installedAt(STRATA_INSTALL_DATADIR);
    // A program of its own built against the build tree's libraries.
    return sourceTree;
}

}  // namespace

const StrataPaths& strataPaths() {
    static const StrataPaths paths = find();
    return paths;
}

}  // namespace strata
