#include "ply_check.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/strings.h"
#include "text_scanner.h"

namespace strata {
namespace {

enum class Encoding { Ascii, LittleEndian, BigEndian };

struct ScalarType {
    int bytes = 0;
    bool isFloat = false;
    bool isSigned = false;
};

ScalarType scalarType(const std::string& name) {
    static const std::map<std::string, ScalarType> types = {
        {"char", {1, false, true}},    {"int8", {1, false, true}},    {"uchar", {1, false, false}},
        {"uint8", {1, false, false}},  {"short", {2, false, true}},   {"int16", {2, false, true}},
        {"ushort", {2, false, false}}, {"uint16", {2, false, false}}, {"int", {4, false, true}},
        {"int32", {4, false, true}},   {"uint", {4, false, false}},   {"uint32", {4, false, false}},
        {"float", {4, true, true}},    {"float32", {4, true, true}},  {"double", {8, true, true}},
        {"float64", {8, true, true}},
    };
    const auto it = types.find(name);
    if (it == types.end()) {
        throw Error("PLY header: unknown property type '" + name + "'");
    }
    return it->second;
}

struct Property {
    std::string name;
    bool isList = false;
    ScalarType countType;  // lists only
    ScalarType valueType;
};

struct Element {
    std::string name;
    long long count = 0;
    std::vector<Property> properties;
};

bool isFaceIndexList(const Element& element, const Property& property) {
    return element.name == "face" && property.isList &&
           (property.name == "vertex_indices" || property.name == "vertex_index");
}

// Reads binary scalars of any PLY type as doubles (exact for every integer type PLY has).
class BinaryCursor {
public:
    BinaryCursor(const std::string& data, std::size_t offset, bool bigEndian)
        : data_(data),
          offset_(offset),
          swap_(bigEndian != (std::endian::native == std::endian::big)) {}

    bool skip(std::size_t bytes) {
        if (data_.size() - offset_ < bytes) {
            return false;
        }
        offset_ += bytes;
        return true;
    }

    bool read(const ScalarType& type, double& value) {
        if (data_.size() - offset_ < static_cast<std::size_t>(type.bytes)) {
            return false;
        }
        unsigned char raw[8];
        std::memcpy(raw, data_.data() + offset_, type.bytes);
        offset_ += type.bytes;
        if (swap_) {
            for (int i = 0; i < type.bytes / 2; ++i) {
                std::swap(raw[i], raw[type.bytes - 1 - i]);
            }
        }
        value = decode(type, raw);
        return true;
    }

private:
    template <typename T>
    static double as(const unsigned char* raw) {
        T v;
        std::memcpy(&v, raw, sizeof(T));
        return static_cast<double>(v);
    }

    static double decode(const ScalarType& type, const unsigned char* raw) {
        switch (type.bytes) {
            case 1:
                return type.isSigned ? as<std::int8_t>(raw) : as<std::uint8_t>(raw);
            case 2:
                return type.isSigned ? as<std::int16_t>(raw) : as<std::uint16_t>(raw);
            case 4:
                if (type.isFloat) {
                    return as<float>(raw);
                }
                return type.isSigned ? as<std::int32_t>(raw) : as<std::uint32_t>(raw);
            default:
                return as<double>(raw);
        }
    }

    const std::string& data_;
    std::size_t offset_;
    bool swap_;
};

// ASCII PLY as vtkPLYReader reads it: one element per line, its values the words of that
// line. VTK reads words past the end of a short line, a line without a line end (the last
// one, cut) or longer than its 4096-byte buffer, and then frees garbage; such lines are errors
// here.
class AsciiCursor {
public:
    AsciiCursor(const std::string& data, std::size_t offset) : data_(data), pos_(offset) {}

    // Moves to the next element's line. Empty: the line is there; else what is wrong with it
    // ("the file ends" also when it ends inside the line: the element is not all there).
    std::string startElement() {
        words_.clear();
        next_ = 0;
        if (pos_ >= data_.size()) {
            return "the file ends";
        }
        const std::size_t end = data_.find('\n', pos_);
        if (end == std::string::npos) {
            return "the file ends";  // inside the element's line
        }
        // vtkPLY's get_words reads lines with fgets into 4096 bytes, the last two its own.
        constexpr std::size_t kLongestLine = 4094;
        if (end + 1 - pos_ > kLongestLine) {
            return "its line is longer than " + std::to_string(kLongestLine) + " characters";
        }
        // fgets stops a C string at a NUL byte: VTK would see a short line. VTK splits words
        // at spaces and tabs only, so other control characters and bytes beyond ASCII are
        // refused rather than guessed at (a trailing '\r' of a CRLF line end is fine).
        if (std::memchr(data_.data() + pos_, '\0', end - pos_) != nullptr) {
            return "its line contains a NUL byte";
        }
        const std::size_t last = end > pos_ && data_[end - 1] == '\r' ? end - 1 : end;
        for (std::size_t k = pos_; k < last; ++k) {
            const auto u = static_cast<unsigned char>(data_[k]);
            if ((u < 0x20 && u != '\t') || u >= 0x7f) {
                return "its line holds the byte " + std::to_string(u) +
                       " (only printable ASCII and tabs)";
            }
        }
        std::size_t i = pos_;
        while (i < end) {
            while (i < end && (data_[i] == ' ' || data_[i] == '\t' || data_[i] == '\r'))
                ++i;
            const std::size_t begin = i;
            while (i < end && data_[i] != ' ' && data_[i] != '\t' && data_[i] != '\r')
                ++i;
            if (i > begin)
                words_.emplace_back(data_.data() + begin, i - begin);
        }
        pos_ = end + 1;
        return {};
    }

    // The next value on the element's line; false when the line has no more.
    bool read(double& value) {
        if (next_ >= words_.size())
            return false;
        const std::string word(words_[next_++]);
        char* end = nullptr;
        value = std::strtod(word.c_str(), &end);
        return end && *end == '\0';
    }

private:
    const std::string& data_;
    std::size_t pos_;
    std::vector<std::string_view> words_;
    std::size_t next_ = 0;
};

std::string plural(long long n, const std::string& name) {
    return std::to_string(n) + " '" + name + "' element" + (n == 1 ? "" : "s");
}

}  // namespace

void checkPlyFile(const std::string& path) {
    // Regular files only, and no larger than the allocation limit (TextScanner::readFile).
    const std::string data = TextScanner::readFile(path);

    std::istringstream header(data);
    std::string line;
    if (!std::getline(header, line) || line.substr(0, 3) != "ply") {
        throw Error("not a PLY file (it must start with 'ply')");
    }
    std::optional<Encoding> encoding;
    std::vector<Element> elements;
    bool ended = false;
    while (std::getline(header, line)) {
        // A header line without its newline means the file was cut inside the header.
        if (header.eof()) {
            throw Error("the file ends inside the PLY header");
        }
        if (!line.empty() && line.back() == '\r') {
            line.pop_back();
        }
        // VTK splits header lines at spaces and tabs only; any other control character or a
        // byte beyond ASCII makes it read the header differently from this check (a vertical
        // tab before end_header made it parse the binary body as header and free garbage).
        if (const auto bad = std::find_if(line.begin(), line.end(),
                                          [](char c) {
                                              const auto u = static_cast<unsigned char>(c);
                                              return (u < 0x20 && c != '\t') || u >= 0x7f;
                                          });
            bad != line.end()) {
            throw Error("PLY header: a line holds the byte " +
                        std::to_string(static_cast<unsigned char>(*bad)) +
                        " (only printable ASCII and tabs)");
        }
        std::istringstream words(line);
        std::string keyword;
        words >> keyword;
        if (keyword == "end_header") {
            ended = true;
            break;
        }
        if (keyword == "format") {
            if (encoding) {
                throw Error("PLY header: a second format line");
            }
            std::string name;
            words >> name;
            if (name == "ascii") {
                encoding = Encoding::Ascii;
            } else if (name == "binary_little_endian") {
                encoding = Encoding::LittleEndian;
            } else if (name == "binary_big_endian") {
                encoding = Encoding::BigEndian;
            } else {
                throw Error("PLY header: unknown format '" + name + "'");
            }
        } else if (keyword == "element") {
            Element element;
            std::string extra;
            if (!(words >> element.name >> element.count) || element.count < 0 ||
                (words >> extra)) {
                throw Error("PLY header: malformed line '" + line + "'");
            }
            elements.push_back(element);
        } else if (keyword == "property") {
            if (elements.empty()) {
                throw Error("PLY header: property before any element");
            }
            Property property;
            std::string type;
            words >> type;
            if (type == "list") {
                std::string countType, valueType;
                words >> countType >> valueType;
                property.isList = true;
                property.countType = scalarType(countType);
                property.valueType = scalarType(valueType);
                if (property.countType.isFloat) {
                    throw Error("PLY header: list count of type " + countType);
                }
            } else {
                property.valueType = scalarType(type);
            }
            if (!(words >> property.name)) {
                throw Error("PLY header: malformed line '" + line + "'");
            }
            elements.back().properties.push_back(property);
        } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
            throw Error("PLY header: unknown line '" + line + "'");
        }
    }
    if (!ended) {
        throw Error("the file ends inside the PLY header (no end_header line)");
    }
    if (!encoding) {
        throw Error("PLY header has no format line");
    }
    const std::size_t bodyOffset = static_cast<std::size_t>(header.tellg());

    long long vertexCount = -1;
    for (const auto& element : elements) {
        if (element.name != "vertex") {
            continue;
        }
        vertexCount = element.count;
        for (const char* axis : {"x", "y", "z"}) {
            bool found = false;
            for (const auto& p : element.properties) {
                found = found || (p.name == axis && !p.isList);
            }
            if (!found) {
                throw Error(std::string("PLY 'vertex' element has no property ") + axis);
            }
        }
    }
    if (vertexCount < 0) {
        throw Error("PLY file has no 'vertex' element");
    }
    // vtkPLYReader reads every face through its vertex index list, uninitialised when the
    // element has none (and then frees a garbage pointer).
    for (const auto& element : elements) {
        if (element.name != "face" || element.count == 0) {
            continue;
        }
        if (std::none_of(element.properties.begin(), element.properties.end(),
                         [&](const Property& p) { return isFaceIndexList(element, p); })) {
            throw Error("PLY 'face' element has no 'vertex_indices' list");
        }
    }
    // Every element takes at least its fixed-size properties (binary; a list at least its
    // count) or one character per property (ASCII): the counts the header claims must fit in
    // the rest of the file before any element is walked.
    const std::uint64_t body = data.size() - std::min(bodyOffset, data.size());
    std::uint64_t needed = 0;
    for (const auto& element : elements) {
        std::uint64_t perElement = 0;
        for (const auto& p : element.properties) {
            perElement += encoding == Encoding::Ascii ? 1
                          : p.isList                  ? p.countType.bytes
                                                      : p.valueType.bytes;
        }
        SizeClaim claim;
        claim.times(static_cast<std::uint64_t>(element.count), "'" + element.name + "' elements")
            .times(perElement, "bytes");
        const auto total = claim.overflows() ? std::nullopt : checkedAdd(needed, claim.value());
        if (!total || *total > body) {
            throw Error("header claims " + claim.describe() + " (at least), the file holds " +
                        std::to_string(body) + " bytes after the header");
        }
        needed = *total;
    }

    BinaryCursor binary(data, bodyOffset, encoding == Encoding::BigEndian);
    // vtkPLYReader frees the property arrays of every element, uninitialised where an element
    // has none, and reads its faces from the 'face' element whether there is one or not.
    for (const auto& element : elements) {
        if (element.count > 0 && element.properties.empty()) {
            throw Error("PLY element '" + element.name + "' has no properties");
        }
    }
    if (std::none_of(elements.begin(), elements.end(),
                     [](const Element& e) { return e.name == "face"; })) {
        throw Error("PLY file has no 'face' element (Strata reads triangle meshes)");
    }
    AsciiCursor ascii(data, encoding == Encoding::Ascii ? bodyOffset : data.size());
    auto readValue = [&](const ScalarType& type, double& value) {
        return encoding == Encoding::Ascii ? ascii.read(value) : binary.read(type, value);
    };
    auto skipValues = [&](const ScalarType& type, long long n) {
        if (encoding != Encoding::Ascii) {
            return binary.skip(static_cast<std::size_t>(n) * type.bytes);
        }
        double ignored;
        for (long long i = 0; i < n; ++i) {
            if (!ascii.read(ignored)) {
                return false;
            }
        }
        return true;
    };
    for (const auto& element : elements) {
        for (long long e = 0; e < element.count; ++e) {
            if (encoding == Encoding::Ascii) {
                const std::string problem = ascii.startElement();
                if (problem == "the file ends") {
                    throw Error("expected " + plural(element.count, element.name) +
                                ", the file ends in element " + std::to_string(e + 1));
                }
                if (!problem.empty()) {
                    throw Error("'" + element.name + "' element " + std::to_string(e + 1) + ": " +
                                problem);
                }
            }
            for (const auto& property : element.properties) {
                auto endsEarly = [&] {
                    if (encoding == Encoding::Ascii) {
                        return Error("'" + element.name + "' element " + std::to_string(e + 1) +
                                     ": its line holds too few values (or one that is not a "
                                     "number)");
                    }
                    return Error("expected " + plural(element.count, element.name) +
                                 ", the file ends in element " + std::to_string(e + 1));
                };
                if (!property.isList) {
                    if (!skipValues(property.valueType, 1)) {
                        throw endsEarly();
                    }
                    continue;
                }
                double count = 0;
                if (!readValue(property.countType, count)) {
                    throw endsEarly();
                }
                if (count < 0 || count != static_cast<double>(static_cast<long long>(count))) {
                    throw Error("'" + element.name + "' element " + std::to_string(e + 1) +
                                ": invalid list length " + std::to_string(count));
                }
                const auto n = static_cast<long long>(count);
                if (!isFaceIndexList(element, property)) {
                    if (!skipValues(property.valueType, n)) {
                        throw endsEarly();
                    }
                    continue;
                }
                for (long long i = 0; i < n; ++i) {
                    double index = 0;
                    if (!readValue(property.valueType, index)) {
                        throw endsEarly();
                    }
                    // Written so that NaN fails too; the index is shown as read (a huge or
                    // fractional one does not fit an integer).
                    if (!(index >= 0 && index < static_cast<double>(vertexCount)) ||
                        index != std::floor(index)) {
                        throw Error("face " + std::to_string(e + 1) + " refers to vertex " +
                                    formatNumber(index) + " of " + std::to_string(vertexCount));
                    }
                }
            }
        }
    }
}

}  // namespace strata
