#include "legacy_vtk_check.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "mapped_file.h"
#include "text_scanner.h"

namespace strata {
namespace {

bool isBlank(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
}

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

std::string upper(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return out;
}

// How vtkDataReader stores the values of one data array.
struct ArrayType {
    enum class Kind { Number, Bit, String, Variant };
    Kind kind = Kind::Number;
    int fileBytes = 0;    // binary bytes per value (Number)
    int memoryBytes = 1;  // bytes per value once VTK holds it
    bool isInteger = false;
    bool isSigned = false;
};

// The type names vtkDataReader::ReadArray knows, matched the way it matches them: in lower case,
// mostly by prefix, in this order (so "int64" reads as "int").
std::optional<ArrayType> arrayType(std::string_view name) {
    using Kind = ArrayType::Kind;
    const std::string t = lower(name);
    auto starts = [&](const char* prefix) { return t.rfind(prefix, 0) == 0; };
    if (starts("bit"))
        return ArrayType{Kind::Bit, 0, 1, true, false};
    if (t == "char" || t == "signed_char")
        return ArrayType{Kind::Number, 1, 1, true, true};
    if (starts("unsigned_char"))
        return ArrayType{Kind::Number, 1, 1, true, false};
    if (starts("short"))
        return ArrayType{Kind::Number, 2, 2, true, true};
    if (starts("unsigned_short"))
        return ArrayType{Kind::Number, 2, 2, true, false};
    // Written as 32-bit int, held as 64-bit vtkIdType.
    if (starts("vtkidtype"))
        return ArrayType{Kind::Number, 4, 8, true, true};
    if (starts("int"))
        return ArrayType{Kind::Number, 4, 4, true, true};
    if (starts("unsigned_int"))
        return ArrayType{Kind::Number, 4, 4, true, false};
    if (starts("long"))
        return ArrayType{Kind::Number, static_cast<int>(sizeof(long)), sizeof(long), true, true};
    if (starts("unsigned_long"))
        return ArrayType{Kind::Number, static_cast<int>(sizeof(long)), sizeof(long), true, false};
    if (starts("vtktypeint64"))
        return ArrayType{Kind::Number, 8, 8, true, true};
    if (starts("vtktypeuint64"))
        return ArrayType{Kind::Number, 8, 8, true, false};
    if (starts("float"))
        return ArrayType{Kind::Number, 4, 4, false, true};
    if (starts("double"))
        return ArrayType{Kind::Number, 8, 8, false, true};
    if (starts("string") || starts("utf8_string"))
        return ArrayType{Kind::String, 0, 1, false, false};
    if (starts("variant"))
        return ArrayType{Kind::Variant, 0, 1, false, false};
    return std::nullopt;
}

// Big-endian integer of `bytes` bytes, as the legacy format stores every binary value.
std::int64_t loadBigEndian(const char* p, int bytes, bool isSigned) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
        v = (v << 8) | static_cast<unsigned char>(p[i]);
    }
    if (isSigned && bytes < 8 && (v >> (8 * bytes - 1)) != 0) {
        v |= ~std::uint64_t(0) << (8 * bytes);
    }
    // Unsigned 64-bit values beyond int64 come out negative and fail the checks that follow.
    return static_cast<std::int64_t>(v);
}

// Reads the file the way vtkDataReader's istream does: words separated by blanks, lines, and
// raw bytes after the line end that follows a binary array's header.
class Cursor {
public:
    explicit Cursor(std::string_view data) : data_(data) {}

    std::size_t remaining() const { return data_.size() - pos_; }
    const char* here() const { return data_.data() + pos_; }
    void skip(std::size_t bytes) { pos_ += std::min(bytes, remaining()); }

    // The next blank-separated word; empty at the end of the file.
    std::string_view word() {
        while (pos_ < data_.size() && isBlank(data_[pos_]))
            ++pos_;
        const std::size_t begin = pos_;
        while (pos_ < data_.size() && !isBlank(data_[pos_]))
            ++pos_;
        return data_.substr(begin, pos_ - begin);
    }
    std::string_view peekWord() {
        const std::size_t saved = pos_;
        const std::string_view w = word();
        pos_ = saved;
        return w;
    }
    // The rest of the current line without its line end; false at the end of the file.
    bool line(std::string_view& out) {
        if (pos_ >= data_.size())
            return false;
        const std::size_t end = data_.find('\n', pos_);
        const std::size_t stop = end == std::string_view::npos ? data_.size() : end;
        out = data_.substr(pos_, stop - pos_);
        if (!out.empty() && out.back() == '\r')
            out.remove_suffix(1);
        pos_ = end == std::string_view::npos ? data_.size() : end + 1;
        return true;
    }
    // What vtkDataReader does before binary data ("suck up newline"): skips the rest of the line.
    void skipLineEnd() {
        std::string_view ignored;
        line(ignored);
    }

private:
    std::string_view data_;
    std::size_t pos_ = 0;
};

// A data array's place in the file, for messages: its section ("VECTORS 'flow'"), what its
// tuples are ("values of 'flow'": "expected 60 values of 'flow'") and their unit in size claims
// ("tuples": "60 tuples x 3 components x 4 bytes").
struct Section {
    std::string name;
    std::string noun;
    std::string tupleUnit;
};

class Checker {
public:
    explicit Checker(std::string_view data) : in_(data) {}

    LegacyVtkSummary run() {
        header();
        std::string_view w = in_.word();
        if (lower(w) != "dataset") {
            throw Error(w.empty()
                            ? std::string("the file ends after the header")
                            : "expected 'DATASET <type>' after the header, got " + quoteToken(w));
        }
        const std::string_view type = in_.word();
        summary_.dataset = upper(type);
        static const char* const kTypes[] = {"STRUCTURED_POINTS", "STRUCTURED_GRID",
                                             "RECTILINEAR_GRID", "POLYDATA", "UNSTRUCTURED_GRID"};
        if (std::find_if(std::begin(kTypes), std::end(kTypes), [&](const char* t) {
                return summary_.dataset == t;
            }) == std::end(kTypes)) {
            throw Error("unsupported DATASET type " + quoteToken(type) +
                        " (STRUCTURED_POINTS, STRUCTURED_GRID, RECTILINEAR_GRID, POLYDATA, "
                        "UNSTRUCTURED_GRID)");
        }
        std::string keyword = geometry();
        finishGeometry();
        attributes(keyword);
        return summary_;
    }

private:
    void header() {
        std::string_view first;
        if (!in_.line(first) || first.substr(0, 22) != "# vtk DataFile Version") {
            throw Error("not a legacy VTK data file (it must start with '# vtk DataFile Version')");
        }
        // As vtkDataReader: "%d.%d" after the prefix, version 0 when it does not parse.
        int major = 0, minor = 0;
        const std::string rest(first.substr(22));
        if (std::sscanf(rest.c_str(), "%d.%d", &major, &minor) == 2) {
            majorVersion_ = major;
        }
        std::string_view title;
        if (!in_.line(title)) {
            throw Error("the file ends inside the header (no title line)");
        }
        const std::string format = lower(in_.word());
        if (format.rfind("ascii", 0) == 0) {
            binary_ = false;
        } else if (format.rfind("binary", 0) == 0) {
            binary_ = true;
        } else {
            throw Error(format.empty()
                            ? std::string("the file ends inside the header")
                            : "expected ASCII or BINARY on line 3, got " + quoteToken(format));
        }
    }

    // A count in a section header (points, cells, tuples): a whole number, at least 0.
    std::uint64_t count(const std::string& section) {
        const std::string_view w = in_.word();
        long long v = 0;
        if (w.empty()) {
            throw Error("the file ends in the " + section + " header");
        }
        if (!parseInteger(w, v) || v < 0) {
            throw Error(section + ": expected a count, got " + quoteToken(w));
        }
        return static_cast<std::uint64_t>(v);
    }

    std::string_view requireWord(const std::string& section) {
        const std::string_view w = in_.word();
        if (w.empty()) {
            throw Error("the file ends in the " + section + " header");
        }
        return w;
    }

    void numbers(const std::string& section, int n) {
        for (int i = 0; i < n; ++i) {
            const std::string_view w = requireWord(section);
            double v;
            if (!parseNumber(w, v)) {
                throw Error(section + ": expected a number, got " + quoteToken(w));
            }
        }
    }

    // Walks `tuples` x `components` values of `typeName`; `onInteger` sees every value of an
    // integer array (cells), in file order.
    void array(std::string_view typeName, std::uint64_t tuples, std::uint64_t components,
               const Section& section,
               const std::function<void(std::int64_t)>& onInteger = nullptr) {
        const auto type = arrayType(typeName);
        if (!type) {
            throw Error(section.name + ": unsupported data type " + quoteToken(typeName));
        }
        if (onInteger && (type->kind != ArrayType::Kind::Number || !type->isInteger)) {
            throw Error(section.name + ": expected an integer type, got " + quoteToken(typeName));
        }
        SizeClaim valueCount;
        valueCount.times(tuples, section.tupleUnit);
        if (components != 1) {
            valueCount.times(components, "components");
        }
        if (valueCount.overflows()) {
            throw Error(section.name + ": header claims " + valueCount.text() +
                        ", which overflows 64 bits");
        }
        const std::uint64_t n = valueCount.value();
        const std::string each =
            components != 1 ? std::to_string(components) + " components each" : std::string();
        const std::string expected = "expected " + std::to_string(tuples) + " " + section.noun;
        const std::string described = expected + (each.empty() ? "" : " (" + each + ")");
        if (n == 0) {
            metadata();
            return;
        }

        if (binary_ && type->kind != ArrayType::Kind::String &&
            type->kind != ArrayType::Kind::Variant) {
            in_.skipLineEnd();
            SizeClaim fileBytes = valueCount;
            fileBytes.times(static_cast<std::uint64_t>(type->fileBytes), "bytes");
            const std::uint64_t bytes = type->kind == ArrayType::Kind::Bit ? n / 8 + (n % 8 != 0)
                                        : fileBytes.overflows()            ? 0
                                                                           : fileBytes.value();
            if (fileBytes.overflows() && type->kind != ArrayType::Kind::Bit) {
                throw Error(section.name + ": header claims " + fileBytes.text() +
                            ", which overflows 64 bits");
            }
            if (bytes > in_.remaining()) {
                throw Error(expected + " (" + (each.empty() ? "" : each + ", ") +
                            std::to_string(bytes) + " bytes), the file ends early (" +
                            std::to_string(in_.remaining()) + " bytes left)");
            }
            checkMemory(valueCount, *type, section);
            if (onInteger) {
                const char* p = in_.here();
                for (std::uint64_t i = 0; i < n; ++i, p += type->fileBytes) {
                    onInteger(loadBigEndian(p, type->fileBytes, type->isSigned));
                }
            }
            in_.skip(static_cast<std::size_t>(bytes));
        } else if (type->kind == ArrayType::Kind::String) {
            strings(n, described);
        } else {
            // Text: every value takes at least one character, which bounds a claim before the
            // values are walked.
            if (n > in_.remaining()) {
                throw Error(described + ", the file ends early (" +
                            std::to_string(in_.remaining()) + " bytes left)");
            }
            checkMemory(valueCount, *type, section);
            const int wordsPerValue = type->kind == ArrayType::Kind::Variant ? 2 : 1;
            for (std::uint64_t i = 0; i < n; ++i) {
                for (int k = 0; k < wordsPerValue; ++k) {
                    const std::string_view w = in_.word();
                    if (w.empty()) {
                        throw Error(described + ", the file ends early (after " +
                                    std::to_string(i) + " of " + std::to_string(n) + " numbers)");
                    }
                    if (type->kind == ArrayType::Kind::Variant) {
                        continue;
                    }
                    if (onInteger) {
                        long long v = 0;
                        if (!parseInteger(w, v)) {
                            throw Error(described + ", number " + std::to_string(i + 1) + " is " +
                                        quoteToken(w));
                        }
                        onInteger(v);
                    } else if (!looksNumeric(w)) {
                        throw Error(described + ", number " + std::to_string(i + 1) + " is " +
                                    quoteToken(w));
                    }
                }
            }
        }
        metadata();
    }

    static bool looksNumeric(std::string_view w) {
        const char c = w.front();
        return std::isdigit(static_cast<unsigned char>(c)) || c == '+' || c == '-' || c == '.' ||
               c == 'n' || c == 'N' || c == 'i' || c == 'I';
    }

    void checkMemory(const SizeClaim& values, const ArrayType& type, const Section& section) {
        SizeClaim bytes = values;
        bytes.times(static_cast<std::uint64_t>(type.memoryBytes), "bytes");
        if (const auto problem = allocationProblem(bytes)) {
            throw Error(section.name + ": " + *problem);
        }
    }

    // String arrays: one (encoded) line per value in ASCII, a length-prefixed byte string per
    // value in binary.
    void strings(std::uint64_t n, const std::string& expected) {
        in_.skipLineEnd();
        for (std::uint64_t i = 0; i < n; ++i) {
            if (!binary_) {
                std::string_view ignored;
                if (!in_.line(ignored)) {
                    throw Error(expected + ", the file ends early (after " + std::to_string(i) +
                                " strings)");
                }
                continue;
            }
            if (in_.remaining() < 1) {
                throw Error(expected + ", the file ends early (after " + std::to_string(i) +
                            " strings)");
            }
            const auto first = static_cast<unsigned char>(*in_.here());
            const int headerType = first >> 6;
            const int headerBytes = headerType == 3   ? 1
                                    : headerType == 2 ? 2
                                    : headerType == 1 ? 4
                                                      : 8;
            if (in_.remaining() < static_cast<std::size_t>(headerBytes)) {
                throw Error(expected + ", the file ends early (after " + std::to_string(i) +
                            " strings)");
            }
            std::uint64_t length =
                static_cast<std::uint64_t>(loadBigEndian(in_.here(), headerBytes, false));
            if (headerBytes < 8) {
                length &= (std::uint64_t(1) << (8 * headerBytes - 2)) - 1;
            }
            in_.skip(static_cast<std::size_t>(headerBytes));
            if (length > in_.remaining()) {
                throw Error(expected + ", string " + std::to_string(i + 1) + " claims " +
                            std::to_string(length) + " bytes, the file ends early (" +
                            std::to_string(in_.remaining()) + " bytes left)");
            }
            in_.skip(static_cast<std::size_t>(length));
        }
    }

    // The optional METADATA block VTK writes after an array: lines up to an empty one.
    void metadata() {
        if (lower(in_.peekWord()).rfind("metadata", 0) != 0) {
            return;
        }
        in_.word();
        in_.skipLineEnd();
        std::string_view line;
        while (in_.line(line) && !line.empty()) {
        }
    }

    void pointId(std::int64_t id, const std::string& section) {
        if (id < 0) {
            throw Error(section + ": a cell refers to point " + std::to_string(id));
        }
        if (id > maxPointId_) {
            maxPointId_ = id;
            maxPointIdSection_ = section;
        }
    }

    // VERTICES, LINES, POLYGONS, TRIANGLE_STRIPS and CELLS: "n size" and `size` values (each
    // cell its point count, then its point ids), or from version 5 "offsets connectivity" and
    // two arrays.
    void cells(const std::string& section, bool keepSizes) {
        const std::uint64_t first = count(section);
        const std::uint64_t second = count(section);
        std::uint64_t cellsRead = 0;
        if (majorVersion_ >= 5) {
            if (first < 1) {
                return;  // vtkDataReader reads nothing more for an empty cell array
            }
            auto expectWord = [&](const char* keyword) {
                const std::string_view w = requireWord(section);
                if (lower(w) != keyword) {
                    throw Error(section + ": expected " + upper(keyword) + ", got " +
                                quoteToken(w));
                }
                return requireWord(section);
            };
            const std::string_view offsetType = expectWord("offsets");
            std::vector<std::int64_t> offsets;
            std::int64_t previous = 0;
            array(offsetType, first, 1, {section + " OFFSETS", "offsets of " + section, "offsets"},
                  [&](std::int64_t v) {
                      if (offsets.empty() ? v != 0 : v < previous) {
                          throw Error(section + ": offset " + std::to_string(offsets.size() + 1) +
                                      " is " + std::to_string(v) +
                                      " (offsets start at 0 and never " + "decrease)");
                      }
                      previous = v;
                      offsets.push_back(v);
                  });
            if (static_cast<std::uint64_t>(offsets.back()) != second) {
                throw Error(section + ": the last offset is " + std::to_string(offsets.back()) +
                            ", the connectivity holds " + std::to_string(second) + " values");
            }
            const std::string_view connectivityType = expectWord("connectivity");
            array(connectivityType, second, 1,
                  {section + " CONNECTIVITY", "point ids of " + section, "values"},
                  [&](std::int64_t id) { pointId(id, section); });
            cellsRead = first - 1;
            if (keepSizes) {
                for (std::size_t i = 1; i < offsets.size(); ++i) {
                    cellSizes_.push_back(static_cast<std::uint64_t>(offsets[i] - offsets[i - 1]));
                }
            }
        } else {
            std::uint64_t idsLeft = 0;
            array("int", second, 1, {section, "values of " + section, "values"},
                  [&](std::int64_t v) {
                      if (idsLeft > 0) {
                          pointId(v, section);
                          --idsLeft;
                          return;
                      }
                      if (v < 0) {
                          throw Error(section + ": cell " + std::to_string(cellsRead + 1) +
                                      " has a point count of " + std::to_string(v));
                      }
                      ++cellsRead;
                      idsLeft = static_cast<std::uint64_t>(v);
                      if (keepSizes) {
                          cellSizes_.push_back(idsLeft);
                      }
                  });
            if (idsLeft > 0) {
                throw Error(section + ": cell " + std::to_string(cellsRead) +
                            " runs past the end of the " + std::to_string(second) +
                            " values the section holds");
            }
            if (cellsRead != first) {
                throw Error(section + ": header claims " + std::to_string(first) + " cells, its " +
                            std::to_string(second) + " values hold " + std::to_string(cellsRead));
            }
        }
        cellCount_ += cellsRead;
    }

    void dimensions(const std::string& section) {
        for (auto& d : dims_.emplace()) {
            const std::string_view w = requireWord(section);
            long long v = 0;
            if (!parseInteger(w, v) || v < 0 || v > 2147483647LL) {
                throw Error(section + ": invalid dimension " + quoteToken(w));
            }
            d = static_cast<std::uint64_t>(v);
        }
    }

    // Reads the data set's geometry; returns the keyword that starts its attributes (empty at
    // the end of the file).
    std::string geometry() {
        const std::string& type = summary_.dataset;
        while (true) {
            const std::string_view w = in_.word();
            if (w.empty()) {
                return {};
            }
            const std::string key = lower(w);
            if (key == "point_data" || key == "cell_data") {
                return key;
            }
            if (key == "field") {
                field();
            } else if (key == "points" && type != "STRUCTURED_POINTS" &&
                       type != "RECTILINEAR_GRID") {
                const std::uint64_t n = count("POINTS");
                array(requireWord("POINTS"), n, 3, {"POINTS", "points", "points"});
                pointsInFile_ = n;
            } else if (key == "dimensions" && type != "POLYDATA" && type != "UNSTRUCTURED_GRID") {
                dimensions("DIMENSIONS");
            } else if (key == "extent" && type == "STRUCTURED_POINTS") {
                std::array<long long, 6> e{};
                for (auto& v : e) {
                    const std::string_view x = requireWord("EXTENT");
                    if (!parseInteger(x, v) || v < -2147483648LL || v > 2147483647LL) {
                        throw Error("EXTENT: expected a whole number, got " + quoteToken(x));
                    }
                }
                auto& d = dims_.emplace();
                for (int a = 0; a < 3; ++a) {
                    d[a] = static_cast<std::uint64_t>(std::max(e[2 * a + 1] - e[2 * a] + 1, 0LL));
                }
            } else if ((key == "spacing" || key == "aspect_ratio" || key == "origin") &&
                       type == "STRUCTURED_POINTS") {
                numbers(upper(key), 3);
            } else if ((key == "x_coordinates" || key == "y_coordinates" ||
                        key == "z_coordinates") &&
                       type == "RECTILINEAR_GRID") {
                const std::string section = upper(key);
                const std::uint64_t n = count(section);
                array(requireWord(section), n, 1, {section, "values of " + section, "values"});
                coordinates_[key[0] - 'x'] = n;
            } else if ((key == "vertices" || key == "lines" || key == "polygons" ||
                        key == "triangle_strips") &&
                       type == "POLYDATA") {
                cells(upper(key), false);
            } else if (key == "cells" && type == "UNSTRUCTURED_GRID") {
                if (sawCells_) {
                    throw Error("CELLS given twice");
                }
                sawCells_ = true;
                cells("CELLS", true);
            } else if (key == "cell_types" && type == "UNSTRUCTURED_GRID") {
                const std::uint64_t n = count("CELL_TYPES");
                std::vector<int> types;
                array("int", n, 1, {"CELL_TYPES", "cell types", "cells"},
                      [&](std::int64_t t) { types.push_back(static_cast<int>(t)); });
                cellTypes_ = std::move(types);
            } else {
                throw Error("unknown keyword " + quoteToken(w) + " in a " + type + " data set");
            }
        }
    }

    // The number of points VTK's cell type `type` needs; `variable` when any count of at least
    // `minimum` does; nullopt for types Strata does not read.
    struct CellShape {
        std::uint64_t count = 0;
        bool variable = false;
    };
    static std::optional<CellShape> cellShape(int type) {
        static const std::pair<int, std::uint64_t> fixed[] = {
            {0, 0},   {1, 1},   {3, 2},   {5, 3},   {8, 4},   {9, 4},   {10, 4}, {11, 8},
            {12, 8},  {13, 6},  {14, 5},  {15, 10}, {16, 12}, {21, 3},  {22, 6}, {23, 8},
            {24, 10}, {25, 20}, {26, 15}, {27, 13}, {28, 9},  {29, 27}, {30, 6}, {31, 12},
            {32, 18}, {33, 24}, {34, 7},  {35, 4},  {37, 19}};
        for (const auto& [t, n] : fixed) {
            if (t == type) {
                return CellShape{n, false};
            }
        }
        // Poly-vertex, poly-line, strip, polygon, quadratic polygon, convex point set.
        static const std::pair<int, std::uint64_t> variable[] = {{2, 1}, {4, 2},  {6, 3},
                                                                 {7, 3}, {36, 6}, {41, 4}};
        for (const auto& [t, n] : variable) {
            if (t == type) {
                return CellShape{n, true};
            }
        }
        return std::nullopt;
    }

    void finishGeometry() {
        const std::string& type = summary_.dataset;
        std::optional<std::uint64_t> gridPoints;
        if (dims_) {
            SizeClaim claim;
            claim.times((*dims_)[0]).times((*dims_)[1]).times((*dims_)[2], "points");
            if (claim.overflows()) {
                throw Error("DIMENSIONS: header claims " + claim.text() +
                            ", which overflows 64 bits");
            }
            gridPoints = claim.value();
            // vtkStructuredData: (n-1) cells along each axis with more than one point.
            std::uint64_t cells = 1;
            for (const std::uint64_t d : *dims_) {
                cells *= d > 1 ? d - 1 : (d == 1 ? 1 : 0);
            }
            cellCount_ = cells;
        }
        if (type == "STRUCTURED_POINTS") {
            summary_.points = gridPoints.value_or(0);
        } else if (type == "RECTILINEAR_GRID") {
            for (int a = 0; a < 3; ++a) {
                // A grid without one of its coordinate arrays has null coordinates in VTK.
                if (gridPoints && *gridPoints > 0 && !coordinates_[a]) {
                    throw Error("the RECTILINEAR_GRID has no " +
                                std::string(1, static_cast<char>('X' + a)) + "_COORDINATES");
                }
                if (dims_ && coordinates_[a] && *coordinates_[a] != (*dims_)[a]) {
                    throw Error(std::string(1, static_cast<char>('X' + a)) + "_COORDINATES has " +
                                std::to_string(*coordinates_[a]) + " values, DIMENSIONS says " +
                                std::to_string((*dims_)[a]));
                }
            }
            summary_.points = gridPoints.value_or(0);
        } else {
            summary_.points = pointsInFile_.value_or(0);
            if (type == "STRUCTURED_GRID" && gridPoints && *gridPoints > 0 && !pointsInFile_) {
                throw Error("the STRUCTURED_GRID has DIMENSIONS but no POINTS");
            }
            if (type == "STRUCTURED_GRID" && gridPoints && pointsInFile_ &&
                *gridPoints != *pointsInFile_) {
                throw Error("POINTS has " + std::to_string(*pointsInFile_) +
                            " points, DIMENSIONS says " + std::to_string(*gridPoints));
            }
        }
        if (maxPointId_ >= 0 && static_cast<std::uint64_t>(maxPointId_) >= summary_.points) {
            throw Error(maxPointIdSection_ + ": a cell refers to point " +
                        std::to_string(maxPointId_) + " of " + std::to_string(summary_.points));
        }
        if (type == "UNSTRUCTURED_GRID" && cellTypes_ && sawCells_) {
            if (cellTypes_->size() != cellSizes_.size()) {
                throw Error("CELL_TYPES has " + std::to_string(cellTypes_->size()) +
                            " entries for " + std::to_string(cellSizes_.size()) + " cells");
            }
            for (std::size_t c = 0; c < cellSizes_.size(); ++c) {
                const int cellType = (*cellTypes_)[c];
                const auto shape = cellShape(cellType);
                if (!shape) {
                    throw Error("CELL_TYPES: cell " + std::to_string(c + 1) + " has type " +
                                std::to_string(cellType) + ", which Strata does not read");
                }
                const std::uint64_t n = cellSizes_[c];
                if (shape->variable ? n < shape->count : n != shape->count) {
                    throw Error("CELLS: cell " + std::to_string(c + 1) + " (type " +
                                std::to_string(cellType) + ") has " + std::to_string(n) +
                                " points, expected " + (shape->variable ? "at least " : "") +
                                std::to_string(shape->count));
                }
            }
        }
        if (type == "UNSTRUCTURED_GRID") {
            // Without both CELLS and CELL_TYPES VTK builds no cells.
            cellCount_ = cellTypes_ && sawCells_ ? cellSizes_.size() : 0;
        }
        summary_.cells = cellCount_;
    }

    // FIELD name n, then n arrays "name components tuples type" (or NULL_ARRAY). Inside
    // POINT_DATA or CELL_DATA, VTK adds the arrays to the points' or cells' data, which later
    // filters index by point or cell: there every array must have `tuplesRequired` tuples.
    void field(std::optional<std::uint64_t> tuplesRequired = std::nullopt,
               const std::string& owner = "") {
        const std::string name(requireWord("FIELD"));
        const std::uint64_t arrays = count("FIELD");
        for (std::uint64_t i = 0; i < arrays; ++i) {
            const std::string_view arrayName = requireWord("FIELD " + name);
            if (arrayName == "NULL_ARRAY") {
                continue;
            }
            const std::string section = "FIELD array '" + std::string(arrayName) + "'";
            const std::uint64_t components = count(section);
            const std::uint64_t tuples = count(section);
            if (tuplesRequired && tuples != *tuplesRequired) {
                throw Error(section + " has " + std::to_string(tuples) + " tuples, " + owner +
                            " has " + std::to_string(*tuplesRequired));
            }
            array(requireWord(section), tuples, components,
                  {section, "values of '" + std::string(arrayName) + "'", "tuples"});
        }
    }

    // POINT_DATA n / CELL_DATA n and their arrays, to the end of the file.
    void attributes(std::string keyword) {
        std::uint64_t tuples = 0;
        std::string owner;
        auto start = [&](const std::string& key) {
            const bool points = key == "point_data";
            const std::string section = points ? "POINT_DATA" : "CELL_DATA";
            owner = section;
            tuples = count(section);
            const std::uint64_t expected = points ? summary_.points : summary_.cells;
            if (tuples != expected) {
                throw Error(section + " " + std::to_string(tuples) + " does not match the " +
                            std::to_string(expected) + (points ? " points" : " cells") +
                            " of the data set");
            }
        };
        if (keyword.empty()) {
            return;
        }
        start(keyword);
        while (true) {
            const std::string_view w = in_.word();
            if (w.empty()) {
                return;
            }
            const std::string key = lower(w);
            if (key == "point_data" || key == "cell_data") {
                start(key);
            } else if (key == "scalars") {
                const std::string name(requireWord("SCALARS"));
                const std::string_view type = requireWord("SCALARS");
                std::uint64_t components = 1;
                std::string next = lower(requireWord("SCALARS"));
                if (next != "lookup_table") {
                    long long c = 0;
                    if (!parseInteger(next, c) || c < 1) {
                        throw Error("SCALARS '" + name + "': expected a component count or " +
                                    "LOOKUP_TABLE, got " + quoteToken(next));
                    }
                    components = static_cast<std::uint64_t>(c);
                    next = lower(requireWord("SCALARS"));
                }
                if (next != "lookup_table") {
                    throw Error("SCALARS '" + name + "': expected LOOKUP_TABLE, got " +
                                quoteToken(next));
                }
                requireWord("SCALARS");
                array(type, tuples, components,
                      {"SCALARS '" + name + "'", "values of '" + name + "'", "tuples"});
            } else if (key == "color_scalars") {
                const std::string name(requireWord("COLOR_SCALARS"));
                const std::uint64_t components = count("COLOR_SCALARS '" + name + "'");
                array(binary_ ? "unsigned_char" : "float", tuples, components,
                      {"COLOR_SCALARS '" + name + "'", "values of '" + name + "'", "tuples"});
            } else if (key == "lookup_table") {
                const std::string name(requireWord("LOOKUP_TABLE"));
                const std::uint64_t size = count("LOOKUP_TABLE '" + name + "'");
                array(binary_ ? "unsigned_char" : "float", size, 4,
                      {"LOOKUP_TABLE '" + name + "'", "colours of '" + name + "'", "colours"});
            } else if (key == "vectors" || key == "normals" || key == "tensors" ||
                       key == "tensors6" || key == "global_ids" || key == "pedigree_ids" ||
                       key == "edge_flags") {
                const std::uint64_t components = key == "vectors" || key == "normals" ? 3
                                                 : key == "tensors"                   ? 9
                                                 : key == "tensors6"                  ? 6
                                                                                      : 1;
                const std::string section = upper(key);
                const std::string name(requireWord(section));
                array(requireWord(section), tuples, components,
                      {section + " '" + name + "'", "values of '" + name + "'", "tuples"});
            } else if (key == "texture_coordinates") {
                const std::string name(requireWord("TEXTURE_COORDINATES"));
                const std::string section = "TEXTURE_COORDINATES '" + name + "'";
                const std::uint64_t dim = count(section);
                if (dim < 1 || dim > 3) {
                    throw Error(section + ": dimension " + std::to_string(dim) +
                                " (1 to 3 supported)");
                }
                array(requireWord(section), tuples, dim,
                      {section, "values of '" + name + "'", "tuples"});
            } else if (key == "field") {
                field(tuples, owner);
            } else {
                throw Error("unknown keyword " + quoteToken(w) + " in the point or cell data");
            }
        }
    }

    Cursor in_;
    bool binary_ = false;
    int majorVersion_ = 0;
    LegacyVtkSummary summary_;
    std::optional<std::uint64_t> pointsInFile_;
    std::optional<std::array<std::uint64_t, 3>> dims_;
    std::array<std::optional<std::uint64_t>, 3> coordinates_;
    std::uint64_t cellCount_ = 0;
    std::int64_t maxPointId_ = -1;
    std::string maxPointIdSection_;
    bool sawCells_ = false;
    std::vector<std::uint64_t> cellSizes_;  // UNSTRUCTURED_GRID, for the CELL_TYPES check
    std::optional<std::vector<int>> cellTypes_;
};

}  // namespace

LegacyVtkSummary checkLegacyVtkFile(const std::string& path) {
    const MappedFile file(path);
    return Checker(file.bytes()).run();
}

}  // namespace strata
