#pragma once

#include <filesystem>

namespace strata {

// Where Strata's own files are: its shaders (glsl/), the project data (data/) and the example
// workspaces.
//  - In the build tree (the running program lies under the build directory): the source
//    tree's folders.
//  - Installed (`cmake --install`): <prefix>/share/strata/{glsl,data,workspaces}, found
//    relative to the running program (<prefix>/bin/strata), so that a moved prefix still
//    works; for a program of its own that links the installed libraries, the prefix Strata was
//    installed to. The source tree is then never looked at.
// STRATA_GLSL_DIR and STRATA_PROJECT_DATA still override the shaders and the data at run time.
struct StrataPaths {
    std::filesystem::path glsl;
    std::filesystem::path data;
    std::filesystem::path workspaces;
    bool installed = false;
};

const StrataPaths& strataPaths();

}  // namespace strata
