#include "vtk_xml_check.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "mapped_file.h"
#include "text_scanner.h"

namespace strata {
namespace {

struct Tag {
    std::string name;
    std::map<std::string, std::string> attributes;
    bool closing = false;      // </name>
    bool selfClosing = false;  // <name ... />
};

bool isSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

// Walks the tags of an XML document; text between tags is skipped. Stops (returns false) at the
// end, at malformed markup, and after <AppendedData ...>, where raw bytes begin.
class TagReader {
public:
    explicit TagReader(std::string_view text) : text_(text) {}

    bool next(Tag& tag) {
        while (true) {
            const std::size_t open = text_.find('<', pos_);
            if (open == std::string_view::npos || open + 1 >= text_.size()) {
                return false;
            }
            pos_ = open + 1;
            if (text_.compare(pos_, 3, "!--") == 0) {
                const std::size_t end = text_.find("-->", pos_);
                if (end == std::string_view::npos)
                    return false;
                pos_ = end + 3;
                continue;
            }
            if (text_[pos_] == '?' || text_[pos_] == '!') {
                const std::size_t end = text_.find('>', pos_);
                if (end == std::string_view::npos)
                    return false;
                pos_ = end + 1;
                continue;
            }
            return parse(tag);
        }
    }

private:
    bool parse(Tag& tag) {
        tag = Tag{};
        if (text_[pos_] == '/') {
            tag.closing = true;
            ++pos_;
        }
        tag.name = name();
        if (tag.name.empty())
            return false;
        while (true) {
            while (pos_ < text_.size() && isSpace(text_[pos_]))
                ++pos_;
            if (pos_ >= text_.size())
                return false;
            if (text_[pos_] == '>') {
                ++pos_;
                return true;
            }
            if (text_.compare(pos_, 2, "/>") == 0) {
                tag.selfClosing = true;
                pos_ += 2;
                return true;
            }
            const std::string key = name();
            if (key.empty() || pos_ >= text_.size() || text_[pos_] != '=')
                return false;
            ++pos_;
            if (pos_ >= text_.size() || (text_[pos_] != '"' && text_[pos_] != '\''))
                return false;
            const char quote = text_[pos_++];
            const std::size_t end = text_.find(quote, pos_);
            if (end == std::string_view::npos)
                return false;
            tag.attributes[key] = std::string(text_.substr(pos_, end - pos_));
            pos_ = end + 1;
        }
    }

    std::string name() {
        const std::size_t begin = pos_;
        while (pos_ < text_.size() && !isSpace(text_[pos_]) && text_[pos_] != '>' &&
               text_[pos_] != '/' && text_[pos_] != '=') {
            ++pos_;
        }
        return std::string(text_.substr(begin, pos_ - begin));
    }

    std::string_view text_;
    std::size_t pos_ = 0;
};

std::optional<std::uint64_t> typeBytes(const std::string& type) {
    static const std::map<std::string, std::uint64_t> sizes = {
        {"Int8", 1},   {"UInt8", 1}, {"Int16", 2},  {"UInt16", 2},  {"Int32", 4},
        {"UInt32", 4}, {"Int64", 8}, {"UInt64", 8}, {"Float32", 4}, {"Float64", 8},
        {"Char", 1},   {"Bit", 1},   {"IdType", 8}, {"String", 1},
    };
    const auto it = sizes.find(type);
    if (it == sizes.end())
        return std::nullopt;
    return it->second;
}

std::optional<std::uint64_t> count(const Tag& tag, const char* key) {
    const auto it = tag.attributes.find(key);
    if (it == tag.attributes.end())
        return std::nullopt;
    long long v = 0;
    if (!parseInteger(it->second, v) || v < 0) {
        throw Error(tag.name + " " + key + "=\"" + it->second + "\" is not a count");
    }
    return static_cast<std::uint64_t>(v);
}

// "0 99 0 49 0 9" -> the points along each axis (100, 50, 10).
std::optional<std::array<std::uint64_t, 3>> extentPoints(const Tag& tag, const char* key) {
    const auto it = tag.attributes.find(key);
    if (it == tag.attributes.end())
        return std::nullopt;
    const auto words = splitWords(it->second);
    std::array<long long, 6> e{};
    if (words.size() != 6) {
        throw Error(tag.name + " " + key + "=\"" + it->second + "\" is not six whole numbers");
    }
    for (std::size_t i = 0; i < 6; ++i) {
        if (!parseInteger(words[i], e[i]) || e[i] < -2147483648LL || e[i] > 2147483647LL) {
            throw Error(tag.name + " " + key + "=\"" + it->second + "\" is not six whole numbers");
        }
    }
    std::array<std::uint64_t, 3> n{};
    for (int a = 0; a < 3; ++a) {
        n[a] = static_cast<std::uint64_t>(std::max(e[2 * a + 1] - e[2 * a] + 1, 0LL));
    }
    return n;
}

// How many data a tuple count in the header stands for, and what it is called in messages.
struct TupleCount {
    SizeClaim claim;  // "100 x 50 x 10 points", "8 points"
    bool known = false;
};

class Checker {
public:
    Checker(std::string_view text, std::uint64_t fileBytes) : text_(text), fileBytes_(fileBytes) {}

    void run() {
        TagReader reader(text_);
        Tag tag;
        std::vector<std::string> stack;
        while (reader.next(tag)) {
            if (tag.closing) {
                if (!stack.empty())
                    stack.pop_back();
                continue;
            }
            visit(tag, stack);
            if (tag.name == "AppendedData")
                return;
            if (!tag.selfClosing)
                stack.push_back(tag.name);
        }
    }

private:
    void visit(const Tag& tag, const std::vector<std::string>& stack) {
        if (tag.name == "VTKFile") {
            const auto it = tag.attributes.find("compressor");
            compressor_ = it == tag.attributes.end() ? "" : it->second;
        } else if (tag.name == "ImageData") {
            if (const auto n = extentPoints(tag, "WholeExtent")) {
                setGrid(*n);
            }
        } else if (tag.name == "Piece") {
            if (const auto n = extentPoints(tag, "Extent")) {
                setGrid(*n);
            }
            if (const auto points = count(tag, "NumberOfPoints")) {
                points_ = TupleCount{};
                points_.claim.times(*points, "points");
                points_.known = true;
            }
            std::uint64_t cells = 0;
            bool anyCells = false;
            for (const char* key :
                 {"NumberOfVerts", "NumberOfLines", "NumberOfStrips", "NumberOfPolys"}) {
                if (const auto n = count(tag, key)) {
                    const auto sum = checkedAdd(cells, *n);
                    if (!sum) {
                        throw Error(std::string("Piece ") + key + " overflows 64 bits");
                    }
                    cells = *sum;
                    anyCells = true;
                }
            }
            if (anyCells) {
                cells_ = TupleCount{};
                cells_.claim.times(cells, "cells");
                cells_.known = true;
            }
        } else if (tag.name == "DataArray" && !stack.empty()) {
            const std::string& parent = stack.back();
            if (parent == "PointData" || parent == "Points") {
                array(tag, parent, points_);
            } else if (parent == "CellData") {
                array(tag, parent, cells_);
            }
        }
    }

    void setGrid(const std::array<std::uint64_t, 3>& n) {
        // The largest extent seen (whole or piece) is what VTK allocates.
        TupleCount points, cells;
        points.claim.times(n[0]).times(n[1]).times(n[2], "points");
        points.known = true;
        cells.claim.times(n[0] > 1 ? n[0] - 1 : 1)
            .times(n[1] > 1 ? n[1] - 1 : 1)
            .times(n[2] > 1 ? n[2] - 1 : 1, "cells");
        cells.known = true;
        if (!points_.known || points.claim.overflows() ||
            (!points_.claim.overflows() && points.claim.value() > points_.claim.value())) {
            points_ = points;
            cells_ = cells;
        }
    }

    void array(const Tag& tag, const std::string& parent, const TupleCount& tuples) {
        if (!tuples.known) {
            return;
        }
        const auto typeIt = tag.attributes.find("type");
        const auto bytes =
            typeIt == tag.attributes.end() ? std::nullopt : typeBytes(typeIt->second);
        if (!bytes) {
            return;  // VTK reports an unknown type itself
        }
        const auto nameIt = tag.attributes.find("Name");
        const std::string section =
            parent + " array" +
            (nameIt == tag.attributes.end() ? std::string() : " '" + nameIt->second + "'");
        std::uint64_t components = parent == "Points" ? 3 : 1;
        if (const auto c = count(tag, "NumberOfComponents")) {
            components = *c;
        }
        SizeClaim values = tuples.claim;
        if (components != 1) {
            values.times(components, "components");
        }
        SizeClaim claim = values;
        claim.times(*bytes, "bytes");
        if (const auto problem = allocationProblem(claim)) {
            throw Error(section + ": " + *problem);
        }
        const auto formatIt = tag.attributes.find("format");
        const std::string format = formatIt == tag.attributes.end() ? "" : formatIt->second;
        if (format == "ascii") {
            // Every text value takes at least one character.
            if (values.value() > fileBytes_) {
                throw Error(section + ": header claims " + values.describe("values") +
                            ", the file holds only " + std::to_string(fileBytes_) + " bytes");
            }
            return;
        }
        // Raw and base64 data are at least as long as the bytes they hold; zlib and LZ4 data
        // grow at most 1032 times (deflate's largest ratio; LZ4's is lower). LZMA has no such
        // bound and is left to the allocation limit.
        std::uint64_t ratio = 1;
        if (compressor_ == "vtkZLibDataCompressor" || compressor_ == "vtkLZ4DataCompressor") {
            ratio = 1032;
        } else if (!compressor_.empty()) {
            return;
        }
        const auto largest = checkedMultiply(fileBytes_, ratio);
        if (largest && claim.value() > *largest) {
            throw Error(section + ": header claims " + claim.describe() + ", the file holds only " +
                        std::to_string(fileBytes_) + " bytes" +
                        (ratio > 1 ? " of compressed data (at most 1032 times as much inflated)"
                                   : std::string()));
        }
    }

    std::string_view text_;
    std::uint64_t fileBytes_;
    std::string compressor_;
    TupleCount points_;
    TupleCount cells_;
};

}  // namespace

void checkVtkXmlFile(const std::string& path) {
    const MappedFile file(path);
    Checker(file.bytes(), file.bytes().size()).run();
}

}  // namespace strata
