#pragma once

#include <string>

#include "core/processor_factory.h"

namespace strata::editor {

struct EditOptions {
    std::string workspace;
    std::string host = "127.0.0.1";
    int port = 8765;  // 0: any free port
    bool openBrowser = true;
};

// `strata edit`: serves the editor page and its JSON API over one network held in memory until
// SIGINT or SIGTERM. Prints the URL (with the access token) on stdout. Returns the exit code;
// throws Error when the workspace cannot be read or the port cannot be bound.
int edit(const ProcessorFactory& factory, const EditOptions& options);

}  // namespace strata::editor
