#pragma once

#include <string>

#include "core/processor_factory.h"

namespace strata::cli {

struct ViewOptions {
    std::string workspace;
    std::string size;     // "WxH", empty: the FragmentCollector's size
    std::string script;   // JSON list of scripted actions (tests, demos); empty: interactive
    bool hidden = false;  // do not show the window (scripted runs)
};

// `strata view`: a GLFW window on the workspace's first HybridCompositor. Mouse: left drag
// orbits, right (or shift + left) drag pans, wheel zooms. Keys: arrows orbit, +/- zoom,
// L next A-buffer layout, E early fragment discarding on/off (applies while dragging),
// C depth complexity on/off, S screenshot, R fit the camera to the data (keeping its
// direction), W write the camera into the workspace file, Q/Esc quit.
int view(const ProcessorFactory& factory, const ViewOptions& options);

}  // namespace strata::cli
