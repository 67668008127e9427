#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace strata {

using Json = nlohmann::ordered_json;

// Pretty-prints JSON for files people read and diff: objects and arrays are broken over lines
// with two-space indents, except that a value whose compact form fits in the remaining width of
// `lineWidth` columns stays on one line (so a colour or a camera reads as one line). Deterministic,
// so save -> load -> save is byte-identical. Ends with a newline.
std::string formatJson(const Json& value, int lineWidth = 100);

// Parses a JSON document that people wrote (a workspace, a script), stricter than the standard
// allows where leniency hides mistakes: a key given twice in one object, a number too large for
// a double (1e999), and nesting deeper than `maxDepth` levels (which would also exhaust the
// stack of code that walks the value) are errors. Throws Error "<sourceName>: ..." naming the
// line and column, or the JSON path ("processors[2].properties: duplicate key 'opacity'").
Json parseJsonDocument(const std::string& text, const std::string& sourceName, int maxDepth = 64);

// "line L, column C" for a byte offset into `text` (1-based), for parse error messages.
std::string lineColumn(const std::string& text, std::size_t byteOffset);

}  // namespace strata
