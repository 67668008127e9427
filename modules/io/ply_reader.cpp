#include "ply_reader.h"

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

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnsignedCharArray.h>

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

struct Header {
    Encoding encoding = Encoding::Ascii;
    std::vector<Element> elements;
    std::size_t bodyOffset = 0;
};

bool isFaceIndexList(const Element& element, const Property& property) {
    return element.name == "face" && property.isList &&
           (property.name == "vertex_indices" || property.name == "vertex_index");
}

std::string plural(long long n, const std::string& name) {
    return std::to_string(n) + " '" + name + "' element" + (n == 1 ? "" : "s");
}

Header readHeader(const std::string& data) {
    std::istringstream in(data);
    std::string line;
    if (!std::getline(in, line) || line.substr(0, 3) != "ply") {
        throw Error("not a PLY file (it must start with 'ply')");
    }
    Header header;
    bool haveFormat = false;
    bool ended = false;
    while (std::getline(in, line)) {
        // A header line without its newline means the file was cut inside the header.
        if (in.eof()) {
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
        if (keyword == "comment" || keyword == "obj_info" || keyword.empty()) {
            continue;  // any text, UTF-8 included
        }
        // Header lines other than comments are ASCII; anything else is reported as it is
        // rather than split somewhere a writer did not mean.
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
        if (keyword == "format") {
            if (haveFormat) {
                throw Error("PLY header: a second format line");
            }
            haveFormat = true;
            std::string name;
            words >> name;
            if (name == "ascii") {
                header.encoding = Encoding::Ascii;
            } else if (name == "binary_little_endian") {
                header.encoding = Encoding::LittleEndian;
            } else if (name == "binary_big_endian") {
                header.encoding = Encoding::BigEndian;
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
            for (const auto& other : header.elements) {
                if (other.name == element.name &&
                    (element.name == "vertex" || element.name == "face")) {
                    throw Error("PLY header: a second '" + element.name + "' element");
                }
            }
            header.elements.push_back(element);
        } else if (keyword == "property") {
            if (header.elements.empty()) {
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
            std::string extra;
            if (!(words >> property.name) || (words >> extra)) {
                throw Error("PLY header: malformed line '" + line + "'");
            }
            auto& properties = header.elements.back().properties;
            if (std::any_of(properties.begin(), properties.end(),
                            [&](const Property& p) { return p.name == property.name; })) {
                throw Error("PLY header: element '" + header.elements.back().name +
                            "' has two properties '" + property.name + "'");
            }
            properties.push_back(property);
        } else {
            throw Error("PLY header: unknown line '" + line + "'");
        }
    }
    if (!ended) {
        throw Error("the file ends inside the PLY header (no end_header line)");
    }
    if (!haveFormat) {
        throw Error("PLY header has no format line");
    }
    header.bodyOffset = static_cast<std::size_t>(in.tellg());
    return header;
}

// Binary scalars of any PLY type as doubles (exact for every integer type PLY has).
class BinaryCursor {
public:
    BinaryCursor(const std::string& data, std::size_t offset, bool bigEndian)
        : data_(data),
          offset_(std::min(offset, data.size())),
          swap_(bigEndian != (std::endian::native == std::endian::big)) {}

    bool read(const ScalarType& type, double& value) {
        if (data_.size() - offset_ < static_cast<std::size_t>(type.bytes)) {
            return false;
        }
        unsigned char raw[8];
        std::memcpy(raw, data_.data() + offset_, static_cast<std::size_t>(type.bytes));
        offset_ += static_cast<std::size_t>(type.bytes);
        if (swap_) {
            std::reverse(raw, raw + type.bytes);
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

// ASCII PLY: one element per line, its values the blank-separated words of that line.
class AsciiCursor {
public:
    AsciiCursor(const std::string& data, std::size_t offset)
        : data_(data), pos_(std::min(offset, data.size())) {}

    // Moves to the next element's line; false at the end of the file.
    bool startElement() {
        words_.clear();
        next_ = 0;
        // Blank lines between elements carry nothing.
        while (pos_ < data_.size()) {
            std::size_t end = data_.find('\n', pos_);
            if (end == std::string::npos) {
                end = data_.size();
            }
            std::size_t i = pos_;
            while (i < end) {
                while (i < end && isBlank(data_[i]))
                    ++i;
                const std::size_t begin = i;
                while (i < end && !isBlank(data_[i]))
                    ++i;
                if (i > begin)
                    words_.emplace_back(data_.data() + begin, i - begin);
            }
            pos_ = std::min(end + 1, data_.size());
            if (!words_.empty()) {
                return true;
            }
        }
        return false;
    }

    enum class Read { Ok, LineEnds, NotANumber };

    Read read(double& value) {
        if (next_ >= words_.size())
            return Read::LineEnds;
        word_ = std::string(words_[next_++]);
        char* end = nullptr;
        value = std::strtod(word_.c_str(), &end);
        return end != word_.c_str() && *end == '\0' ? Read::Ok : Read::NotANumber;
    }

    // The last word read, for messages (control bytes escaped by the caller's oneLine).
    const std::string& word() const { return word_; }

private:
    static bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

    const std::string& data_;
    std::size_t pos_;
    std::vector<std::string_view> words_;
    std::size_t next_ = 0;
    std::string word_;
};

// What a vertex property becomes.
enum class Role { X, Y, Z, NX, NY, NZ, Red, Green, Blue, Alpha, Field, Skip };

Role vertexRole(const Property& p) {
    static const std::map<std::string, Role> roles = {
        {"x", Role::X},
        {"y", Role::Y},
        {"z", Role::Z},
        {"nx", Role::NX},
        {"ny", Role::NY},
        {"nz", Role::NZ},
        {"red", Role::Red},
        {"green", Role::Green},
        {"blue", Role::Blue},
        {"alpha", Role::Alpha},
        {"diffuse_red", Role::Red},
        {"diffuse_green", Role::Green},
        {"diffuse_blue", Role::Blue},
    };
    if (p.isList) {
        return Role::Skip;
    }
    const auto it = roles.find(p.name);
    return it == roles.end() ? Role::Field : it->second;
}

unsigned char colorByte(double v, const ScalarType& type) {
    if (type.isFloat) {
        v *= 255.0;
    }
    return static_cast<unsigned char>(std::clamp(std::round(v), 0.0, 255.0));
}

class Reader {
public:
    explicit Reader(const std::string& data) : data_(data), header_(readHeader(data)) {}

    vtkSmartPointer<vtkPolyData> read() {
        checkCountsFit();
        checkShape();
        prepareVertexArrays();
        BinaryCursor binary(data_, header_.bodyOffset, header_.encoding == Encoding::BigEndian);
        AsciiCursor ascii(data_, header_.bodyOffset);
        binary_ = &binary;
        ascii_ = &ascii;
        for (const Element& element : header_.elements) {
            for (long long e = 0; e < element.count; ++e) {
                readElement(element, e);
            }
        }
        return assemble();
    }

private:
    void checkShape() {
        const Element* vertex = find("vertex");
        if (!vertex) {
            throw Error("PLY file has no 'vertex' element");
        }
        for (const char* axis : {"x", "y", "z"}) {
            if (std::none_of(vertex->properties.begin(), vertex->properties.end(),
                             [&](const Property& p) { return p.name == axis && !p.isList; })) {
                throw Error(std::string("PLY 'vertex' element has no property ") + axis);
            }
        }
        vertexCount_ = vertex->count;
        const Element* face = find("face");
        if (!face) {
            throw Error("PLY file has no 'face' element (Strata reads triangle meshes)");
        }
        if (face->count > 0 &&
            std::none_of(face->properties.begin(), face->properties.end(),
                         [&](const Property& p) { return isFaceIndexList(*face, p); })) {
            throw Error("PLY 'face' element has no 'vertex_indices' list");
        }
        for (const auto& element : header_.elements) {
            if (element.count > 0 && element.properties.empty()) {
                throw Error("PLY element '" + element.name + "' has no properties");
            }
        }
    }

    // Every element takes at least its fixed-size properties (binary; a list at least its
    // count) or one character per property (ASCII): the counts the header claims must fit in
    // the rest of the file before anything is allocated for them.
    void checkCountsFit() const {
        const std::uint64_t body =
            data_.size() - std::min<std::uint64_t>(header_.bodyOffset, data_.size());
        std::uint64_t needed = 0;
        for (const auto& element : header_.elements) {
            std::uint64_t perElement = 0;
            for (const auto& p : element.properties) {
                perElement += header_.encoding == Encoding::Ascii ? 1
                              : p.isList ? static_cast<std::uint64_t>(p.countType.bytes)
                                         : static_cast<std::uint64_t>(p.valueType.bytes);
            }
            SizeClaim claim;
            claim
                .times(static_cast<std::uint64_t>(element.count), "'" + element.name + "' elements")
                .times(perElement, "bytes");
            const auto total = claim.overflows() ? std::nullopt : checkedAdd(needed, claim.value());
            if (!total || *total > body) {
                throw Error("header claims " + claim.describe() + " (at least), the file holds " +
                            std::to_string(body) + " bytes after the header");
            }
            needed = *total;
        }
    }

    void prepareVertexArrays() {
        const Element& vertex = *find("vertex");
        const auto n = static_cast<std::size_t>(vertex.count);
        roles_.clear();
        for (const auto& p : vertex.properties) {
            const Role role = vertexRole(p);
            roles_.push_back(role);
            if (role == Role::Field) {
                fields_.emplace_back(p.name, std::vector<float>());
                fields_.back().second.reserve(n);
            }
        }
        auto has = [&](Role r) { return std::count(roles_.begin(), roles_.end(), r) > 0; };
        hasNormals_ = has(Role::NX) && has(Role::NY) && has(Role::NZ);
        hasColors_ = has(Role::Red) && has(Role::Green) && has(Role::Blue);
        hasAlpha_ = hasColors_ && has(Role::Alpha);
        positions_.reserve(3 * n);
        if (hasNormals_)
            normals_.reserve(3 * n);
        if (hasColors_)
            colors_.reserve((hasAlpha_ ? 4 : 3) * n);
    }

    void readElement(const Element& element, long long e) {
        const bool ascii = header_.encoding == Encoding::Ascii;
        // Messages are made only when one is thrown: this runs for every element of the file.
        auto where = [&] { return "'" + element.name + "' element " + std::to_string(e + 1); };
        // What is read: property k's value (item -2), its list length (-1) or list value item.
        auto what = [&](std::size_t k, long long item) {
            const std::string name = "'" + element.properties[k].name + "'";
            if (item == -2)
                return name;
            if (item == -1)
                return "the length of " + name;
            return "value " + std::to_string(item + 1) + " of " + name;
        };
        if (ascii && !ascii_->startElement()) {
            throw Error("expected " + plural(element.count, element.name) +
                        ", the file ends in element " + std::to_string(e + 1));
        }
        auto value = [&](const ScalarType& type, std::size_t k, long long item) {
            double v = 0;
            if (!ascii) {
                if (!binary_->read(type, v)) {
                    throw Error("expected " + plural(element.count, element.name) +
                                ", the file ends in element " + std::to_string(e + 1));
                }
                return v;
            }
            switch (ascii_->read(v)) {
                case AsciiCursor::Read::Ok:
                    return v;
                case AsciiCursor::Read::LineEnds:
                    throw Error(where() + ": its line ends before " + what(k, item));
                case AsciiCursor::Read::NotANumber:
                    break;
            }
            throw Error(where() + ": " + what(k, item) + " is '" + oneLine(ascii_->word()) +
                        "', not a number");
        };
        const bool isVertex = element.name == "vertex";
        double xyz[3] = {0, 0, 0}, normal[3] = {0, 0, 0};
        unsigned char rgba[4] = {0, 0, 0, 255};
        std::size_t field = 0;
        for (std::size_t k = 0; k < element.properties.size(); ++k) {
            const Property& property = element.properties[k];
            if (!property.isList) {
                const double v = value(property.valueType, k, -2);
                if (!isVertex) {
                    continue;
                }
                switch (roles_[k]) {
                    case Role::X:
                    case Role::Y:
                    case Role::Z: {
                        if (!std::isfinite(v)) {
                            throw Error(where() + ": " + what(k, -2) + " is " + formatNumber(v));
                        }
                        xyz[static_cast<int>(roles_[k]) - static_cast<int>(Role::X)] = v;
                        break;
                    }
                    case Role::NX:
                    case Role::NY:
                    case Role::NZ:
                        normal[static_cast<int>(roles_[k]) - static_cast<int>(Role::NX)] = v;
                        break;
                    case Role::Red:
                    case Role::Green:
                    case Role::Blue:
                    case Role::Alpha:
                        rgba[static_cast<int>(roles_[k]) - static_cast<int>(Role::Red)] =
                            colorByte(v, property.valueType);
                        break;
                    case Role::Field:
                        fields_[field++].second.push_back(static_cast<float>(v));
                        break;
                    case Role::Skip:
                        break;
                }
                continue;
            }
            const double count = value(property.countType, k, -1);
            if (count < 0 || count != std::floor(count)) {
                throw Error(where() + ": invalid list length " + formatNumber(count));
            }
            const auto n = static_cast<long long>(count);
            const bool indices = isFaceIndexList(element, property);
            if (indices) {
                faceOffsets_.push_back(static_cast<vtkIdType>(faceIndices_.size()));
            }
            for (long long i = 0; i < n; ++i) {
                const double v = value(property.valueType, k, i);
                if (!indices) {
                    continue;
                }
                // Written so that NaN fails too; the index is shown as read (a huge or
                // fractional one does not fit an integer).
                if (!(v >= 0 && v < static_cast<double>(vertexCount_)) || v != std::floor(v)) {
                    throw Error("face " + std::to_string(e + 1) + " refers to vertex " +
                                formatNumber(v) + " of " + std::to_string(vertexCount_));
                }
                faceIndices_.push_back(static_cast<vtkIdType>(v));
            }
        }
        if (!isVertex) {
            return;
        }
        positions_.insert(positions_.end(), {static_cast<float>(xyz[0]), static_cast<float>(xyz[1]),
                                             static_cast<float>(xyz[2])});
        if (hasNormals_) {
            normals_.insert(normals_.end(),
                            {static_cast<float>(normal[0]), static_cast<float>(normal[1]),
                             static_cast<float>(normal[2])});
        }
        if (hasColors_) {
            colors_.insert(colors_.end(), rgba, rgba + (hasAlpha_ ? 4 : 3));
        }
    }

    vtkSmartPointer<vtkPolyData> assemble() {
        auto poly = vtkSmartPointer<vtkPolyData>::New();
        const auto n = static_cast<vtkIdType>(positions_.size() / 3);
        vtkNew<vtkPoints> points;
        points->SetDataTypeToFloat();
        points->SetNumberOfPoints(n);
        std::copy(positions_.begin(), positions_.end(),
                  static_cast<float*>(points->GetVoidPointer(0)));
        poly->SetPoints(points);
        if (hasNormals_) {
            vtkNew<vtkFloatArray> normals;
            normals->SetName("Normals");
            normals->SetNumberOfComponents(3);
            normals->SetNumberOfTuples(n);
            std::copy(normals_.begin(), normals_.end(), normals->GetPointer(0));
            poly->GetPointData()->SetNormals(normals);
        }
        if (hasColors_) {
            vtkNew<vtkUnsignedCharArray> colors;
            colors->SetName(hasAlpha_ ? "RGBA" : "RGB");
            colors->SetNumberOfComponents(hasAlpha_ ? 4 : 3);
            colors->SetNumberOfTuples(n);
            std::copy(colors_.begin(), colors_.end(), colors->GetPointer(0));
            poly->GetPointData()->SetScalars(colors);
        }
        for (const auto& [name, values] : fields_) {
            vtkNew<vtkFloatArray> array;
            array->SetName(name.c_str());
            array->SetNumberOfTuples(n);
            std::copy(values.begin(), values.end(), array->GetPointer(0));
            poly->GetPointData()->AddArray(array);
        }
        vtkNew<vtkIdTypeArray> offsets, connectivity;
        faceOffsets_.push_back(static_cast<vtkIdType>(faceIndices_.size()));
        offsets->SetNumberOfTuples(static_cast<vtkIdType>(faceOffsets_.size()));
        std::copy(faceOffsets_.begin(), faceOffsets_.end(), offsets->GetPointer(0));
        connectivity->SetNumberOfTuples(static_cast<vtkIdType>(faceIndices_.size()));
        std::copy(faceIndices_.begin(), faceIndices_.end(), connectivity->GetPointer(0));
        vtkNew<vtkCellArray> polys;
        polys->SetData(offsets, connectivity);
        poly->SetPolys(polys);
        return poly;
    }

    const Element* find(const std::string& name) const {
        for (const auto& element : header_.elements) {
            if (element.name == name) {
                return &element;
            }
        }
        return nullptr;
    }

    const std::string& data_;
    Header header_;
    long long vertexCount_ = 0;
    std::vector<Role> roles_;  // per vertex property
    bool hasNormals_ = false, hasColors_ = false, hasAlpha_ = false;
    std::vector<float> positions_, normals_;
    std::vector<unsigned char> colors_;
    std::vector<std::pair<std::string, std::vector<float>>> fields_;
    std::vector<vtkIdType> faceOffsets_, faceIndices_;
    BinaryCursor* binary_ = nullptr;
    AsciiCursor* ascii_ = nullptr;
};

}  // namespace

vtkSmartPointer<vtkPolyData> readPlyFile(const std::string& path) {
    // Regular files only, and no larger than the allocation limit (TextScanner::readFile).
    const std::string data = TextScanner::readFile(path);
    return Reader(data).read();
}

}  // namespace strata
