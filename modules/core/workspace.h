#pragma once

#include <filesystem>
#include <string>

#include "json_format.h"

namespace strata {

class Network;
class ProcessorFactory;

// The saved form of a network (DESIGN §2):
//
//   {"strata": 1,
//    "processors": [{"id": "...", "type": "...", "properties": {only non-default values}}],
//    "connections": [["proc.outport", "proc.inport"], ...],
//    "links": [["proc.property", "proc.property"], ...],
//    "editor": {"positions": {"id": [x, y]}}}
//
// Saving is deterministic, so save -> load -> save gives the same bytes. File paths in
// properties stay as written and are resolved against the workspace's folder first.
class Workspace {
public:
    static constexpr int kVersion = 1;

    // Loads into an empty network. Every error names the file and the JSON path:
    // "heart.json: processors.iso.properties.isoValue: expected a number, got string \"x\"".
    static void load(Network& network, const ProcessorFactory& factory,
                     const std::filesystem::path& file);
    // As load(), from text; `sourceName` prefixes messages, `directory` is the folder relative
    // file paths are resolved against.
    static void loadFromString(Network& network, const ProcessorFactory& factory,
                               const std::string& text, const std::string& sourceName,
                               const std::filesystem::path& directory);

    // Applies "ID.PROPERTY=VALUE" (the command line's --set): VALUE is JSON if it parses as
    // JSON, else taken as a string, so both look.opacity=0.4 and src.file=heart.vtk work.
    // Throws UsageError naming the assignment, the property and the offending value.
    static void applyAssignment(Network& network, const std::string& assignment);

    static Json toJson(const Network& network);
    static std::string toString(const Network& network);
    // Atomic: a temporary file renamed over `file`.
    static void save(const Network& network, const std::filesystem::path& file);
};

}  // namespace strata
