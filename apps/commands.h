#pragma once

#include <string>
#include <vector>

namespace strata::cli {

struct RunOptions {
    std::string workspace;
    std::string outputDirectory = "out";   // where writers write (relative names inside it)
    std::vector<std::string> writable;     // further folders writers may write into
    std::vector<std::string> assignments;  // "id.property=value"
    std::string size;                      // "WxH", empty: keep
    std::string statsFile;                 // empty: none
    int orbit = 0;                         // > 0: that many frames around the scene
    std::string path;                      // a camera path of the workspace, by name
    bool interactive = false;              // the path is camera motion: early discarding applies
};

// Each returns the process exit code; runtime errors are thrown as strata::Error (exit 1),
// usage errors as strata::UsageError (exit 2).
int run(const RunOptions& options);
int validate(const std::string& workspace);
int info(bool json);
// The processor reference as Markdown (docs/processors.md is this output).
int reference();

}  // namespace strata::cli
