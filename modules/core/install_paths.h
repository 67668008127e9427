#pragma once

#include <filesystem>

namespace strata {

// Where Strata's own files are: its shaders (glsl/), the project data (data/) and the example
// workspaces.
//  - In the build tree (libstrata_core.so or the running program lies under the build
//    directory): the source tree's folders.
//  - Installed (`cmake --install`): <prefix>/share/strata/{glsl,data,workspaces}, found
//    relative to the loaded libstrata_core.so (<prefix>/lib), so that a moved prefix still
//    works for the strata command, a program of its own and the Python module alike; failing
//    that, relative to the running program, then the prefix Strata was installed to. The source
//    tree is then never looked at.
// STRATA_GLSL_DIR and STRATA_PROJECT_DATA still override the shaders and the data at run time.
struct StrataPaths {
    std::filesystem::path glsl;
    std::filesystem::path data;
    std::filesystem::path workspaces;
    std::filesystem::path editor;  // the node editor's page (strata edit)
    bool installed = false;
};

const StrataPaths& strataPaths();

}  // namespace strata
