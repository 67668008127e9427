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

// "line L, column C" for a byte offset into `text` (1-based), for parse error messages.
std::string lineColumn(const std::string& text, std::size_t byteOffset);

}  // namespace strata
