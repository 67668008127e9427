#include "json_format.h"

#include <set>
#include <vector>

#include "error.h"

namespace strata {
namespace {

// One-line form with a space after ':' and ',' (nlohmann's compact dump has none).
std::string oneLine(const Json& value) {
    if (!value.is_object() && !value.is_array())
        return value.dump();
    std::string out = value.is_object() ? "{" : "[";
    bool first = true;
    for (auto it = value.begin(); it != value.end(); ++it) {
        if (!first)
            out += ", ";
        first = false;
        if (value.is_object())
            out += Json(it.key()).dump() + ": ";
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
        if (!first)
            out += ",\n";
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
    out +=
        "\n" + std::string(static_cast<std::size_t>(indent), ' ') + (value.is_object() ? "}" : "]");
}

// A first pass over the text with nlohmann's SAX interface: it sees every key and number as
// parsed, with the path to it, before any value is built.
class DocumentChecker : public nlohmann::json_sax<Json> {
public:
    DocumentChecker(const std::string& text, int maxDepth) : text_(text), maxDepth_(maxDepth) {}

    const std::string& error() const { return error_; }

    bool null() override { return value(); }
    bool boolean(bool) override { return value(); }
    bool number_integer(number_integer_t) override { return value(); }
    bool number_unsigned(number_unsigned_t) override { return value(); }
    bool number_float(number_float_t, const string_t&) override { return value(); }
    bool string(string_t&) override { return value(); }
    bool binary(binary_t&) override { return value(); }
    bool start_object(std::size_t) override { return open(true); }
    bool end_object() override { return close(); }
    bool start_array(std::size_t) override { return open(false); }
    bool end_array() override { return close(); }
    bool key(string_t& key) override {
        Level& level = stack_.back();
        level.key.clear();  // the path is now the object's
        if (!level.keys.insert(key).second) {
            return fail(path() + ": duplicate key " + Json(key).dump() +
                        " (each key may appear once in an object)");
        }
        level.key = key;
        return true;
    }
    bool parse_error(std::size_t position, const std::string&,
                     const nlohmann::detail::exception& e) override {
        std::string reason = e.what();
        if (auto at = reason.find("parse error"); at != std::string::npos) {
            if (auto colon = reason.find(": ", at); colon != std::string::npos) {
                reason = reason.substr(colon + 2);
            }
        } else if (auto bracket = reason.find("] "); bracket != std::string::npos) {
            reason = reason.substr(bracket + 2);  // "[json.exception.out_of_range.406] ..."
        }
        // nlohmann's position is one past the offending character.
        const std::string where = lineColumn(text_, position > 0 ? position - 1 : 0);
        const std::string inside = stack_.empty() ? "" : " (in " + path() + ")";
        error_ = "malformed JSON at " + where + ": " + reason + (stack_.size() > 1 ? inside : "");
        return false;
    }

private:
    struct Level {
        bool object;
        std::size_t index = 0;
        std::string key;
        std::set<std::string> keys;
    };

    bool value() {
        if (!stack_.empty() && !stack_.back().object)
            ++stack_.back().index;
        return true;
    }
    bool open(bool object) {
        value();
        if (static_cast<int>(stack_.size()) >= maxDepth_) {
            return fail(path() + ": nested deeper than " + std::to_string(maxDepth_) + " levels");
        }
        stack_.push_back(Level{object});
        return true;
    }
    bool close() {
        stack_.pop_back();
        return true;
    }
    bool fail(const std::string& message) {
        error_ = message;
        return false;
    }
    // "processors[2].properties.opacity"; the element being read, not the next one.
    std::string path() const {
        std::string out;
        for (std::size_t i = 0; i < stack_.size(); ++i) {
            const Level& level = stack_[i];
            if (level.object) {
                if (level.key.empty())
                    continue;
                out += (out.empty() ? "" : ".") + level.key;
            } else if (level.index > 0) {
                out += "[" + std::to_string(level.index - 1) + "]";
            }
        }
        return out.empty() ? std::string("the top level") : out;
    }

    const std::string& text_;
    int maxDepth_;
    std::vector<Level> stack_;
    std::string error_;
};

}  // namespace

Json parseJsonDocument(const std::string& text, const std::string& sourceName, int maxDepth) {
    DocumentChecker checker(text, maxDepth);
    if (!Json::sax_parse(text, &checker) || !checker.error().empty()) {
        throw Error(sourceName + ": " +
                    (checker.error().empty() ? std::string("malformed JSON") : checker.error()));
    }
    return Json::parse(text);
}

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
