#include "vtk_xml_check.h"

#include <algorithm>
#include <array>
#include <cmath>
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

    // Just past the last tag read (its '>').
    std::size_t position() const { return pos_; }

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

// Where a binary DataArray's bytes are: inline base64 text, or an offset into <AppendedData>.
struct BinaryArray {
    std::string section;          // "PointData array 'density'", for messages
    bool appended = false;        // else inline base64 (format="binary")
    std::uint64_t offset = 0;     // appended: from the first byte of the appended data
    std::size_t inlineBegin = 0;  // inline: the first byte after the tag
};

bool isBase64(char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '+' ||
           c == '/';
}

int base64Value(char c) {
    if (c >= 'A' && c <= 'Z')
        return c - 'A';
    if (c >= 'a' && c <= 'z')
        return c - 'a' + 26;
    if (c >= '0' && c <= '9')
        return c - '0' + 52;
    return c == '+' ? 62 : 63;
}

// Reads the header in front of a binary array: raw bytes of the file, or bytes decoded from
// base64 text (whitespace skipped, as vtkBase64InputStream does). Hand-written: the header is
// a few words, and VTK's own decoder would read it only after the allocation this guards.
class ArrayBytes {
public:
    ArrayBytes(std::string_view text, std::size_t begin, bool base64)
        : text_(text), pos_(std::min(begin, text.size())), base64_(base64) {}

    // Reads n bytes (the caller has checked that n is at most left()); false when the data
    // end first.
    bool read(std::size_t n, std::vector<unsigned char>& out) {
        out.clear();
        if (!base64_) {
            if (text_.size() - pos_ < n)
                return false;
            out.assign(text_.begin() + static_cast<std::ptrdiff_t>(pos_),
                       text_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
            pos_ += n;
            return true;
        }
        while (out.size() < n) {
            int quantum[4] = {0, 0, 0, 0};
            int got = 0;
            while (got < 4 && pos_ < text_.size()) {
                const char c = text_[pos_];
                if (isSpace(c)) {
                    ++pos_;
                } else if (isBase64(c)) {
                    quantum[got++] = base64Value(c);
                    ++pos_;
                } else {
                    break;  // '=' padding, '<' or anything else ends the quantum
                }
            }
            if (got < 2)
                return false;
            while (pos_ < text_.size() && text_[pos_] == '=')
                ++pos_;
            const unsigned char bytes[3] = {
                static_cast<unsigned char>(quantum[0] << 2 | quantum[1] >> 4),
                static_cast<unsigned char>((quantum[1] & 15) << 4 | quantum[2] >> 2),
                static_cast<unsigned char>((quantum[2] & 3) << 6 | quantum[3])};
            for (int k = 0; k < got - 1 && out.size() < n; ++k)
                out.push_back(bytes[k]);
            if (got < 4 && out.size() < n)
                return false;
        }
        return true;
    }

    // The most bytes the rest of the file can hold from here: raw bytes, or what base64 text
    // of that length decodes to.
    std::uint64_t left() const {
        const std::uint64_t chars = text_.size() - pos_;
        return base64_ ? chars / 4 * 3 + 2 : chars;
    }

private:
    std::string_view text_;
    std::size_t pos_;
    bool base64_;
};

// Word `index` of `size` bytes in the given byte order.
std::uint64_t word(const std::vector<unsigned char>& bytes, std::size_t index, std::size_t size,
                   bool bigEndian) {
    std::uint64_t v = 0;
    for (std::size_t k = 0; k < size; ++k) {
        v = v << 8 | bytes[index * size + (bigEndian ? k : size - 1 - k)];
    }
    return v;
}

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
            if (tag.name == "DataArray") {
                record(tag, stack, reader.position());
            }
            if (tag.name == "AppendedData") {
                appended(tag, reader.position());
                break;
            }
            if (!tag.selfClosing)
                stack.push_back(tag.name);
        }
        for (const BinaryArray& a : arrays_) {
            if (!a.appended) {
                blocks(a, ArrayBytes(text_, a.inlineBegin, true));
            }
        }
    }

private:
    // Where the array's data are for VTK: inline base64 (format="binary") or an offset into
    // <AppendedData> (format="appended", or any other format or none with an offset, which
    // VTK reads as appended too). ASCII arrays have no header.
    void record(const Tag& tag, const std::vector<std::string>& stack, std::size_t end) {
        const auto formatIt = tag.attributes.find("format");
        const std::string format = formatIt == tag.attributes.end() ? "" : formatIt->second;
        if (format == "ascii" || (format != "binary" && !tag.attributes.contains("offset"))) {
            return;
        }
        BinaryArray a;
        const auto nameIt = tag.attributes.find("Name");
        a.section = (stack.empty() ? std::string() : stack.back() + " ") + "array" +
                    (nameIt == tag.attributes.end() ? std::string() : " '" + nameIt->second + "'");
        if (format == "binary") {
            if (tag.selfClosing)
                return;  // no data: VTK reports it
            a.inlineBegin = end;
        } else {
            const auto offset = count(tag, "offset");
            if (!offset)
                return;  // VTK reports the missing offset
            a.appended = true;
            a.offset = *offset;
        }
        arrays_.push_back(a);
    }

    // <AppendedData encoding="raw|base64">, whitespace, '_', then the data; offsets count from
    // the byte after '_' (characters of base64 text when so encoded). Without the '_', VTK
    // takes the first byte after the whitespace for the data's first
    // (vtkXMLDataParser::FindAppendedDataPosition), and so does this.
    void appended(const Tag& tag, std::size_t end) {
        const auto encodingIt = tag.attributes.find("encoding");
        const bool base64 = encodingIt != tag.attributes.end() && encodingIt->second == "base64";
        std::size_t start = end;
        while (start < text_.size() && isSpace(text_[start]))
            ++start;
        if (start < text_.size() && text_[start] == '_')
            ++start;
        for (const BinaryArray& a : arrays_) {
            if (!a.appended)
                continue;
            const auto at = checkedAdd(std::uint64_t{start}, a.offset);
            if (!at || *at > text_.size()) {
                throw Error(a.section + ": offset=\"" + std::to_string(a.offset) +
                            "\" is past the end of the file (" +
                            std::to_string(text_.size() - start) + " bytes of appended data)");
            }
            blocks(a, ArrayBytes(text_, static_cast<std::size_t>(*at), base64));
        }
    }

    // The header in front of a binary array, in header_type words of the file's byte order:
    // uncompressed, the byte count; compressed, [blocks, block size, last block size, then the
    // compressed size of each block]. VTK allocates the size table and each block's buffers
    // from these words before it reads anything else, so they must fit in the file first.
    void blocks(const BinaryArray& a, ArrayBytes bytes) {
        const std::size_t w = headerWord_;
        std::vector<unsigned char> header;
        auto fileHolds = [](std::uint64_t left) {
            return ", the file holds only " + std::to_string(left) + " bytes after it";
        };
        if (compressor_.empty()) {
            if (!bytes.read(w, header))
                throw Error(a.section + ": the file ends inside its size header");
            const std::uint64_t size = word(header, 0, w, bigEndian_);
            if (size > bytes.left()) {
                throw Error(a.section + ": its header claims " + std::to_string(size) + " bytes" +
                            fileHolds(bytes.left()));
            }
            return;
        }
        if (!bytes.read(3 * w, header))
            throw Error(a.section + ": the file ends inside its compression header");
        const std::uint64_t blockCount = word(header, 0, w, bigEndian_);
        const std::uint64_t blockSize = word(header, 1, w, bigEndian_);
        const std::uint64_t lastSize = word(header, 2, w, bigEndian_);
        if (blockCount > bytes.left() / w) {
            throw Error(a.section + ": its compression header claims " +
                        std::to_string(blockCount) + " blocks" + fileHolds(bytes.left()));
        }
        if (blockCount == 0)
            return;
        if (lastSize > blockSize) {
            throw Error(a.section + ": its last block (" + std::to_string(lastSize) +
                        " bytes) is larger than a block (" + std::to_string(blockSize) + ")");
        }
        SizeClaim block;
        block.times(blockSize, "bytes per block");
        if (const auto problem = allocationProblem(block)) {
            throw Error(a.section + ": its compression " + *problem);
        }
        if (!bytes.read(static_cast<std::size_t>(blockCount) * w, header))
            throw Error(a.section + ": the file ends inside its compression header");
        std::uint64_t compressed = 0;
        for (std::uint64_t b = 0; b < blockCount; ++b) {
            const std::uint64_t size = word(header, static_cast<std::size_t>(b), w, bigEndian_);
            const auto sum = checkedAdd(compressed, size);
            if (!sum || *sum > bytes.left()) {
                throw Error(a.section + ": its compressed blocks add up to more than the " +
                            std::to_string(bytes.left()) + " bytes the file holds after them");
            }
            compressed = *sum;
            // zlib and LZ4 inflate at most 1032 times (deflate's largest ratio; LZ4's is
            // lower); LZMA has no such bound and is left to the allocation limit.
            const std::uint64_t inflated =
                b + 1 == blockCount && lastSize > 0 ? lastSize : blockSize;
            if (boundedRatio() && size < inflated / 1032 + (inflated % 1032 != 0 ? 1 : 0)) {
                throw Error(a.section + ": block " + std::to_string(b + 1) + " claims " +
                            std::to_string(inflated) + " bytes inflated from " +
                            std::to_string(size) + " (at most 1032 times as many)");
            }
        }
    }

    bool boundedRatio() const {
        return compressor_ == "vtkZLibDataCompressor" || compressor_ == "vtkLZ4DataCompressor";
    }

    void visit(const Tag& tag, const std::vector<std::string>& stack) {
        if (tag.name == "VTKFile") {
            const auto it = tag.attributes.find("compressor");
            compressor_ = it == tag.attributes.end() ? "" : it->second;
            const auto typeIt = tag.attributes.find("header_type");
            headerWord_ = typeIt != tag.attributes.end() && typeIt->second == "UInt64" ? 8 : 4;
            const auto orderIt = tag.attributes.find("byte_order");
            bigEndian_ = orderIt != tag.attributes.end() && orderIt->second == "BigEndian";
        } else if (tag.name == "ImageData" || tag.name == "RectilinearGrid" ||
                   tag.name == "StructuredGrid") {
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
            for (const char* key : {"NumberOfVerts", "NumberOfLines", "NumberOfStrips",
                                    "NumberOfPolys", "NumberOfCells"}) {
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
    std::size_t headerWord_ = 4;  // header_type UInt32 (the default) or UInt64
    bool bigEndian_ = false;
    std::vector<BinaryArray> arrays_;
    TupleCount points_;
    TupleCount cells_;
};

}  // namespace

VtkXmlReferences readVtkXmlReferences(const std::string& path) {
    const MappedFile file(path);
    TagReader reader(file.bytes());
    Tag tag;
    VtkXmlReferences refs;
    bool sawFile = false;
    // Which tag names a file, and by which attribute: the pieces of a parallel file
    // (<Piece Source=...>), the blocks of a multiblock file and the steps of a collection
    // (<DataSet file=...>).
    std::vector<std::string>* section = nullptr;  // inside <PointData>, <PCellData>, ...
    while (reader.next(tag)) {
        const bool pointSection = tag.name == "PointData" || tag.name == "PPointData";
        const bool cellSection = tag.name == "CellData" || tag.name == "PCellData";
        if (tag.closing) {
            if (pointSection || cellSection) {
                section = nullptr;
            }
            continue;
        }
        if (!sawFile) {
            if (tag.name != "VTKFile") {
                throw Error("not a VTK XML file (its first element is <" + tag.name +
                            ">, expected <VTKFile>)");
            }
            const auto type = tag.attributes.find("type");
            if (type == tag.attributes.end()) {
                throw Error("<VTKFile> has no type attribute");
            }
            refs.type = type->second;
            sawFile = true;
            continue;
        }
        if ((pointSection || cellSection) && !tag.selfClosing) {
            section = pointSection ? &refs.pointArrays : &refs.cellArrays;
            continue;
        }
        if (section && (tag.name == "DataArray" || tag.name == "PDataArray")) {
            const auto name = tag.attributes.find("Name");
            if (name != tag.attributes.end() &&
                std::find(section->begin(), section->end(), name->second) == section->end()) {
                section->push_back(name->second);
            }
            continue;
        }
        const char* key = tag.name == "Piece" ? "Source" : tag.name == "DataSet" ? "file" : nullptr;
        if (!key) {
            if (tag.name == "AppendedData") {
                break;
            }
            continue;
        }
        const auto it = tag.attributes.find(key);
        if (it == tag.attributes.end()) {
            continue;  // an inline piece, or a block without data
        }
        VtkXmlReference ref;
        ref.file = it->second;
        const auto time = tag.attributes.find("timestep");
        if (time != tag.attributes.end()) {
            double t = 0;
            if (!parseNumber(time->second, t) || !std::isfinite(t)) {
                throw Error("DataSet file=\"" + ref.file + "\": timestep=\"" + time->second +
                            "\" is not a number");
            }
            ref.time = t;
        }
        refs.files.push_back(std::move(ref));
    }
    if (!sawFile) {
        throw Error("not a VTK XML file (no <VTKFile> element)");
    }
    return refs;
}

void checkVtkXmlFile(const std::string& path) {
    const MappedFile file(path);
    Checker(file.bytes(), file.bytes().size()).run();
}

}  // namespace strata
