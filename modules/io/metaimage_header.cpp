#include "metaimage_header.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/error.h"

namespace strata {
namespace {

std::string trim(const std::string& s) {
    const auto begin = s.find_first_not_of(" \t\r\n");
    if (begin == std::string::npos) {
        return "";
    }
    const auto end = s.find_last_not_of(" \t\r\n");
    return s.substr(begin, end - begin + 1);
}

std::vector<double> numbers(const std::string& key, const std::string& value) {
    std::istringstream in(value);
    std::vector<double> out;
    double x;
    while (in >> x) {
        out.push_back(x);
    }
    if (!in.eof()) {
        throw Error(key + " = " + value + ": expected numbers");
    }
    return out;
}

bool boolean(const std::string& value) {
    std::string v;
    for (char c : value) {
        v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    }
    return v == "true" || v == "1" || v == "yes";
}

// Bytes per value of the element types whose size metaio defines independently of the
// platform (MET_LONG follows the compiler's long and is left unchecked).
std::optional<long long> elementBytes(const std::string& type) {
    static const std::map<std::string, long long> sizes = {
        {"MET_CHAR", 1},  {"MET_UCHAR", 1},  {"MET_SHORT", 2},     {"MET_USHORT", 2},
        {"MET_INT", 4},   {"MET_UINT", 4},   {"MET_LONG_LONG", 8}, {"MET_ULONG_LONG", 8},
        {"MET_FLOAT", 4}, {"MET_DOUBLE", 8},
    };
    const auto it = sizes.find(type);
    if (it == sizes.end()) {
        return std::nullopt;
    }
    return it->second;
}

}  // namespace

MetaImageHeader parseMetaImageHeader(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        throw Error("cannot open the file");
    }
    // The header is text lines "Key = Value" ending with ElementDataFile; for .mha the voxels
    // follow right after that line. A real header is a few hundred bytes.
    constexpr std::size_t kMaxHeaderBytes = 1 << 16;
    std::map<std::string, std::string> fields;
    std::string line;
    int lineNumber = 0;
    std::size_t consumed = 0;
    bool sawDataFile = false;
    while (consumed < kMaxHeaderBytes && std::getline(in, line)) {
        ++lineNumber;
        consumed += line.size() + 1;
        const std::string text = trim(line);
        if (text.empty()) {
            continue;
        }
        const auto eq = text.find('=');
        const bool printable = std::all_of(text.begin(), text.end(), [](char c) {
            return std::isprint(static_cast<unsigned char>(c)) || c == '\t';
        });
        if (eq == std::string::npos || eq == 0 || !printable) {
            throw Error("not a MetaImage header: line " + std::to_string(lineNumber) +
                        " is not 'Key = Value'");
        }
        const std::string key = trim(text.substr(0, eq));
        fields[key] = trim(text.substr(eq + 1));
        if (key == "ElementDataFile") {
            sawDataFile = true;
            break;
        }
    }
    if (!sawDataFile) {
        throw Error("not a MetaImage header: no ElementDataFile line");
    }

    MetaImageHeader header;
    header.localDataOffset = consumed;
    auto require = [&](const char* key) -> const std::string& {
        const auto it = fields.find(key);
        if (it == fields.end()) {
            throw Error(std::string("MetaImage header lacks ") + key);
        }
        return it->second;
    };
    if (const auto it = fields.find("ObjectType"); it != fields.end() && it->second != "Image") {
        throw Error("MetaImage ObjectType is '" + it->second + "', expected 'Image'");
    }
    const auto ndims = numbers("NDims", require("NDims"));
    if (ndims.size() != 1 || ndims[0] < 1 || ndims[0] > 3) {
        throw Error("MetaImage NDims = " + require("NDims") + " (1 to 3 supported)");
    }
    header.dimensionCount = static_cast<int>(ndims[0]);
    for (double d : numbers("DimSize", require("DimSize"))) {
        if (d < 1 || d != static_cast<double>(static_cast<long long>(d))) {
            throw Error("MetaImage DimSize = " + require("DimSize") +
                        ": expected positive integers");
        }
        header.dimensions.push_back(static_cast<long long>(d));
    }
    if (static_cast<int>(header.dimensions.size()) != header.dimensionCount) {
        throw Error("MetaImage DimSize = " + require("DimSize") +
                    " does not have NDims = " + std::to_string(header.dimensionCount) + " values");
    }
    header.elementType = require("ElementType");
    header.dataFile = require("ElementDataFile");
    if (const auto it = fields.find("ElementNumberOfChannels"); it != fields.end()) {
        const auto c = numbers(it->first, it->second);
        if (c.size() != 1 || c[0] < 1) {
            throw Error("MetaImage ElementNumberOfChannels = " + it->second);
        }
        header.channels = static_cast<int>(c[0]);
    }
    if (const auto it = fields.find("BinaryData"); it != fields.end()) {
        header.binary = boolean(it->second);
    }
    if (const auto it = fields.find("CompressedData"); it != fields.end()) {
        header.compressed = boolean(it->second);
    }
    if (const auto it = fields.find("CompressedDataSize"); it != fields.end()) {
        const auto s = numbers(it->first, it->second);
        if (s.size() == 1 && s[0] > 0) {
            header.compressedSize = static_cast<long long>(s[0]);
        }
    }
    if (const auto it = fields.find("HeaderSize"); it != fields.end()) {
        const auto s = numbers(it->first, it->second);
        if (s.size() == 1) {
            header.headerSize = static_cast<long long>(s[0]);
        }
    }
    for (const char* key : {"TransformMatrix", "Rotation", "Orientation"}) {
        const auto it = fields.find(key);
        if (it == fields.end()) {
            continue;
        }
        const auto m = numbers(key, it->second);
        const int n = header.dimensionCount;
        if (static_cast<int>(m.size()) != n * n) {
            throw Error(std::string("MetaImage ") + key + " = " + it->second + " does not have " +
                        std::to_string(n * n) + " values");
        }
        // metaio stores the matrix axis by axis (ITK reads row i as the direction of axis i),
        // which is the column layout of glm.
        glm::dmat3 axes(1.0);
        for (int axis = 0; axis < n; ++axis) {
            for (int row = 0; row < n; ++row) {
                axes[axis][row] = m[axis * n + row];
            }
        }
        header.orientation = axes;
        break;
    }
    return header;
}

void checkMetaImageData(const std::string& path, const MetaImageHeader& header) {
    namespace fs = std::filesystem;
    // LIST and file-name patterns spread the slices over several files, and ASCII data has no
    // fixed size; metaio checks those itself.
    if (!header.binary || header.dataFile == "LIST" ||
        header.dataFile.find_first_of(" %") != std::string::npos) {
        return;
    }
    const bool local = header.dataFile == "LOCAL";
    const fs::path dataPath =
        local ? fs::path(path) : fs::path(path).parent_path() / header.dataFile;
    std::error_code ec;
    if (!fs::is_regular_file(dataPath, ec)) {
        throw Error("data file '" + header.dataFile + "' (ElementDataFile) not found");
    }
    const auto fileBytes = static_cast<long long>(fs::file_size(dataPath, ec));
    if (header.headerSize < 0) {
        return;
    }
    long long available = fileBytes - header.headerSize;
    if (local) {
        available -= static_cast<long long>(header.localDataOffset);
    }
    const std::string where = local ? "" : " in '" + header.dataFile + "'";
    if (header.compressed) {
        if (header.compressedSize && available < *header.compressedSize) {
            throw Error("expected " + std::to_string(*header.compressedSize) +
                        " bytes of compressed voxel data" + where + ", found " +
                        std::to_string(std::max(available, 0LL)) + ": the file ends early");
        }
        return;
    }
    const auto bytes = elementBytes(header.elementType);
    if (!bytes) {
        return;
    }
    long long expected = *bytes * header.channels;
    for (long long d : header.dimensions) {
        expected *= d;
    }
    if (available < expected) {
        throw Error("expected " + std::to_string(expected) + " bytes of voxel data" + where +
                    ", found " + std::to_string(std::max(available, 0LL)) +
                    ": the file ends early");
    }
}

}  // namespace strata
