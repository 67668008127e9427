#pragma once

#include <string>
#include <vector>

#include "core/processor_factory.h"
#include "movie.h"

namespace strata::cli {

// The built-in processors, then the plugin modules of STRATA_MODULE_PATH, then `modules` (the
// --module files, in order). Module errors are thrown as strata::Error (exit 1).
ProcessorFactory makeFactory(const std::vector<std::string>& modules);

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
    bool fit = false;                      // every FragmentCollector frames its inputs
    std::string frames;                    // "A:B[:STEP]": part of the animation, empty: all
    std::vector<std::string> sweeps;       // "id.property=v1,v2,...": their product is rendered
    MovieOptions movie;                    // --movie FILE.mp4, --fps, --quality, --keep-frames
    // When set, receives (writer id, file) for every file an animation frame wrote.
    std::vector<std::pair<std::string, std::string>>* written = nullptr;
    double mpiTimeout = 600.0;          // under MPI: the longest silence of the other ranks
    std::string distribute = "frames";  // under MPI: "frames" split, "data" bricks per rank
};

// Each returns the process exit code; runtime errors are thrown as strata::Error (exit 1),
// usage errors as strata::UsageError (exit 2).
int run(const ProcessorFactory& factory, const RunOptions& options);
int validate(const ProcessorFactory& factory, const std::string& workspace);
int info(const ProcessorFactory& factory, bool json);
// The processor reference as Markdown (docs/processors.md is this output).
int reference(const ProcessorFactory& factory);

}  // namespace strata::cli
