#include "json_format.h"

namespace strata {
namespace {

// One-line form with a space after ':' and ',' (nlohmann's compact dump has none).
std::string oneLine(const Json& value) {
    if (!value.is_object() && !value.is_array()) return value.dump();
    std::string out = value.is_object() ? "{" : "[";
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
        if (!first) out += ", ";
        first = false;
        if (value.is_object()) out += Json(it.key()).dump() + ": ";
        out += oneLine(*it);
    }
    return out + (value.is_object() ? "}" : "]");
}

void format(const Json& value, int indent, int column, int lineWidth, std::string& out) {
    const std::string single = oneLine(value);
    const bool container = value.is_object() || value.is_array();
    if (!container || value.empty() || column + static_cast<int>(single.size()) <= lineWidth) {
        out += single;
        return;
    }
    const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
    out += value.is_object() ? "{\n" : "[\n";
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
        if (!first) out += ",\n";
        first = false;
        out += pad;
        int col = indent + 2;
        if (value.is_object()) {
            const std::string key = Json(it.key()).dump() + ": ";
            out += key;
            col += static_cast<int>(key.size());
        }
        // A trailing ',' follows every element but the last; keep room for it.
        format(*it, indent + 2, col + 1, lineWidth, out);
    }
    out += "\n" + std::string(static_cast<std::size_t>(indent), ' ') +
           (value.is_object() ? "}" : "]");
}

}  // namespace

std::string formatJson(const Json& value, int lineWidth) {
    std::string out;
    format(value, 0, 0, lineWidth, out);
    out += "\n";
    return out;
}

std::string lineColumn(const std::string& text, std::size_t byteOffset) {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < byteOffset && i < text.size(); ++i) {
        if (text[i] == '\n') {
            ++line;
            column = 1;
        } else {
            ++column;
        }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
}

}  // namespace strata
