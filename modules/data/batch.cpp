#include "batch.h"

#include <map>
#include <regex>

#include "core/error.h"
#include "core/network.h"
#include "core/property.h"

namespace strata {

FrameRange parseFrameRange(const std::string& text, int frameCount) {
    static const std::regex pattern(R"((\d{1,7}):(\d{1,7})(?::(\d{1,7}))?)");
    std::smatch match;
    if (!std::regex_match(text, match, pattern)) {
        throw UsageError("--frames '" + text +
                         "': expected FIRST:LAST or FIRST:LAST:STEP (frames " +
                         "FIRST <= i < LAST), e.g. 0:10 or 0:36:4");
    }
    FrameRange range{std::stoi(match[1]), std::stoi(match[2]),
                     match[3].matched ? std::stoi(match[3]) : 1};
    if (range.step < 1)
        throw UsageError("--frames '" + text + "': the step must be at least 1");
    if (range.first >= range.last) {
        throw UsageError("--frames '" + text + "': the range is empty (FIRST must be below LAST, " +
                         "which is excluded)");
    }
    if (range.last > frameCount) {
        throw UsageError("--frames '" + text + "': the animation has " +
                         std::to_string(frameCount) + " frames (0 to " +
                         std::to_string(frameCount - 1) + "), LAST may be at most " +
                         std::to_string(frameCount));
    }
    return range;
}

namespace {

// The pieces of `text` between the commas outside [], {} and "..." (backslash escapes inside
// quotes), so JSON arrays and strings stay whole.
std::vector<std::string> splitTopLevel(const std::string& text, const std::string& what) {
    std::vector<std::string> pieces(1);
    int depth = 0;
    bool quoted = false, escaped = false;
    for (const char c : text) {
        if (quoted) {
            escaped = !escaped && c == '\\';
            if (c == '"' && !escaped)
                quoted = false;
        } else if (c == '"') {
            quoted = true;
        } else if (c == '[' || c == '{') {
            ++depth;
        } else if (c == ']' || c == '}') {
            if (--depth < 0)
                throw UsageError(what + ": '" + c + "' without its opening bracket");
        } else if (c == ',' && depth == 0) {
            pieces.emplace_back();
            continue;
        }
        pieces.back() += c;
    }
    if (depth != 0 || quoted)
        throw UsageError(what + ": an unclosed bracket or quote");
    return pieces;
}

std::string fileLabel(const std::string& text) {
    std::string label;
    for (const char c : text) {
        const bool keep = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                          (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '+' || c == '-';
        if (keep)
            label += c;
        else if (c == ',' || c == ' ' || c == ':')
            label += '_';
    }
    return label;
}

void addValue(SweepAxis& axis, const std::string& text, Json value, const std::string& what) {
    for (std::size_t i = 0; i < axis.values.size(); ++i) {
        if (axis.values[i] == value)
            throw UsageError(what + ": the value '" + text + "' is given twice");
    }
    axis.texts.push_back(text);
    axis.values.push_back(std::move(value));
    axis.labels.push_back(fileLabel(text));
}

}  // namespace

SweepAxis parseSweep(const std::string& text) {
    const auto equals = text.find('=');
    if (equals == std::string::npos || equals == 0) {
        throw UsageError("--sweep '" + text + "': expected ID.PROPERTY=VALUE1,VALUE2,...");
    }
    SweepAxis axis;
    axis.path = text.substr(0, equals);
    const std::string what = "--sweep " + axis.path;
    if (axis.path.find('.') == std::string::npos)
        throw UsageError(what + ": expected ID.PROPERTY before '='");
    for (const std::string& piece : splitTopLevel(text.substr(equals + 1), what)) {
        if (piece.empty())
            throw UsageError(what + ": an empty value (two commas, or one at an end)");
        Json value = piece;
        if (Json::accept(piece)) {
            try {
                value = parseJsonDocument(piece, what);
            } catch (const Error& e) {
                throw UsageError(e.what());
            }
        }
        addValue(axis, piece, std::move(value), what);
    }
    return axis;
}

SweepAxis sweepAxis(const std::string& path, const std::vector<Json>& values,
                    const std::string& who) {
    SweepAxis axis;
    axis.path = path;
    const std::string what = who + " " + path;
    if (values.empty())
        throw UsageError(what + ": no values to sweep");
    for (const Json& value : values)
        addValue(axis, value.is_string() ? value.get<std::string>() : value.dump(), value, what);
    return axis;
}

void checkSweep(Network& network, const std::vector<SweepAxis>& axes, const std::string& who) {
    std::map<std::string, int> seen;
    for (const SweepAxis& axis : axes) {
        const std::string what = who + " " + axis.path;
        if (seen[axis.path]++ > 0)
            throw UsageError(what + ": the property is swept twice");
        Property* property = nullptr;
        try {
            property = &network.property(axis.path);
        } catch (const Error& e) {
            const std::string message = e.what();
            throw UsageError(what + ": " +
                             (message.rfind("network: ", 0) == 0 ? message.substr(9) : message));
        }
        const Json original = property->toJson();
        for (std::size_t i = 0; i < axis.values.size(); ++i) {
            try {
                property->setJson(axis.values[i], what);
            } catch (const Error& e) {
                property->setJson(original, what);
                throw UsageError(std::string(e.what()) + " (value '" + axis.texts[i] + "')");
            }
        }
        property->setJson(original, what);
    }
}

std::vector<BatchItem> batchItems(const std::vector<int>& frames,
                                  const std::vector<SweepAxis>& axes, const std::string& who) {
    std::size_t combinations = 1;
    for (const SweepAxis& axis : axes)
        combinations *= axis.values.size();
    const std::vector<int> frameList = frames.empty() ? std::vector<int>{-1} : frames;
    std::vector<BatchItem> items;
    std::map<std::string, std::string> suffixes;  // suffix -> the values that made it
    for (std::size_t c = 0; c < combinations; ++c) {
        BatchItem base;
        std::size_t rest = c;
        std::string written;
        for (const SweepAxis& axis : axes) {
            // The first axis varies slowest, as nested loops in the order given.
            std::size_t stride = 1;
            for (const SweepAxis* a = &axis + 1; a != axes.data() + axes.size(); ++a)
                stride *= a->values.size();
            const std::size_t index = rest / stride;
            rest %= stride;
            base.values.push_back(index);
            base.suffix += "_" + axis.path + "=" + axis.labels[index];
            written += (written.empty() ? "" : ", ") + axis.path + "=" + axis.texts[index];
        }
        if (!axes.empty()) {
            const auto [it, fresh] = suffixes.emplace(base.suffix, written);
            if (!fresh) {
                throw UsageError(who + ": " + it->second + " and " + written +
                                 " would write the same file names (*" + base.suffix +
                                 "): file names keep only letters, digits and ._+-");
            }
        }
        for (const int frame : frameList) {
            BatchItem item = base;
            item.frame = frame;
            items.push_back(std::move(item));
        }
    }
    return items;
}

}  // namespace strata
