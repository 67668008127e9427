#include "ply_check.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "core/error.h"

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

class AsciiCursor {
public:
    AsciiCursor(const std::string& data, std::size_t offset) : in_(data.substr(offset)) {}
    bool read(double& value) { return static_cast<bool>(in_ >> value); }

private:
    std::istringstream in_;
};

std::string plural(long long n, const std::string& name) {
    return std::to_string(n) + " '" + name + "' element" + (n == 1 ? "" : "s");
}

}  // namespace

void checkPlyFile(const std::string& path) {
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        throw Error("cannot open the file");
    }
    const std::string data((std::istreambuf_iterator<char>(file)),
                           std::istreambuf_iterator<char>());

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
        std::istringstream words(line);
        std::string keyword;
        words >> keyword;
        if (keyword == "end_header") {
            ended = true;
            break;
        }
        if (keyword == "format") {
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
            if (!(words >> element.name >> element.count) || element.count < 0) {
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

    BinaryCursor binary(data, bodyOffset, encoding == Encoding::BigEndian);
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
            for (const auto& property : element.properties) {
                auto endsEarly = [&] {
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
                    if (index < 0 || index >= static_cast<double>(vertexCount)) {
                        throw Error("face " + std::to_string(e + 1) + " refers to vertex " +
                                    std::to_string(static_cast<long long>(index)) + " of " +
                                    std::to_string(vertexCount));
                    }
                }
            }
        }
    }
}

}  // namespace strata
