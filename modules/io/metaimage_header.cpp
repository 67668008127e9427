#include "metaimage_header.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "mapped_file.h"
#include "reader_support.h"

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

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

// DimSize and ElementNumberOfChannels end up in VTK's int extents and component counts.
constexpr double kMaxCount = 2147483647.0;
// Byte offsets and sizes fit in a signed 64-bit file offset (2^62 keeps the casts exact).
constexpr double kMaxBytes = 4611686018427387904.0;

// Walks a zlib stream without keeping its output: it must end cleanly (Z_STREAM_END) after
// `expected` bytes (at most that many, when the element size is not known exactly).
// Returns the stream's length in bytes.
std::uint64_t checkCompressedStream(std::string_view data, std::uint64_t expected, bool exact,
                                    const std::string& where) {
#ifdef STRATA_HAVE_ZLIB
    z_stream z{};
    if (inflateInit(&z) != Z_OK)
        throw Error("zlib failed to start");
    std::vector<unsigned char> window(std::size_t(1) << 16);
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(data.size(), 0xffffffffu));
    std::uint64_t produced = 0;
    int status = Z_OK;
    while (status == Z_OK && produced <= expected) {
        z.next_out = window.data();
        z.avail_out = static_cast<uInt>(window.size());
        status = inflate(&z, Z_NO_FLUSH);
        produced += window.size() - z.avail_out;
    }
    const std::string message = z.msg ? z.msg : "";
    const std::uint64_t consumed = z.total_in;
    inflateEnd(&z);
    if (status != Z_STREAM_END && produced <= expected) {
        throw Error("the compressed voxel data" + where + " is corrupt or cut short (" +
                    (message.empty() ? "the zlib stream does not end" : "zlib: " + message) +
                    " after " + std::to_string(produced) + " of " + std::to_string(expected) +
                    " bytes)");
    }
    if (produced > expected || (exact && produced != expected)) {
        throw Error("the compressed voxel data" + where + " inflates to " +
                    (produced > expected ? "more than " : "") + std::to_string(produced) +
                    " bytes, but the header claims " + std::to_string(expected));
    }
    return consumed;
#else
    (void)expected;
    (void)exact;
    (void)where;
    return data.size();
#endif
}

}  // namespace

MetaImageHeader parseMetaImageHeader(const std::string& path) {
    if (const auto problem = notARegularFile(path)) {
        throw Error(*problem);
    }
    std::ifstream file(path, std::ios::binary);
    if (!file) {
        throw Error("cannot open the file");
    }
    // The header is text lines "Key = Value" ending with ElementDataFile; for .mha the voxels
    // follow right after that line. A real header is a few hundred bytes; only so much is read,
    // so that a file without line ends is not read whole as one line.
    constexpr std::size_t kMaxHeaderBytes = 1 << 16;
    std::string head(kMaxHeaderBytes, '\0');
    file.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(file.gcount()));
    std::istringstream in(head);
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
        // VTK's extents are int; the range check also keeps the cast below defined.
        if (!(d >= 1 && d <= kMaxCount) || d != std::floor(d)) {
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
        if (c.size() != 1 || !(c[0] >= 1 && c[0] <= kMaxCount) || c[0] != std::floor(c[0])) {
            throw Error("MetaImage ElementNumberOfChannels = " + it->second);
        }
        header.channels = static_cast<int>(c[0]);
    }
    if (const auto it = fields.find("BinaryData"); it != fields.end()) {
        header.binary = boolean(it->second);
    }
    for (const char* key : {"BinaryDataByteOrderMSB", "ElementByteOrderMSB"}) {
        if (const auto it = fields.find(key); it != fields.end())
            header.bigEndian = boolean(it->second);
    }
    if (const auto it = fields.find("CompressedData"); it != fields.end()) {
        header.compressed = boolean(it->second);
    }
    if (const auto it = fields.find("CompressedDataSize"); it != fields.end()) {
        const auto s = numbers(it->first, it->second);
        // metaio allocates what this says, (size_t)-1 for -1: only a positive whole size is read.
        if (s.size() != 1 || !(s[0] > 0) || s[0] != std::floor(s[0])) {
            throw Error("MetaImage CompressedDataSize = " + it->second +
                        " (expected a positive number of bytes)");
        }
        if (!(s[0] <= kMaxBytes)) {
            throw Error("MetaImage CompressedDataSize = " + it->second + " is too large");
        }
        header.compressedSize = static_cast<long long>(s[0]);
    }
    if (const auto it = fields.find("HeaderSize"); it != fields.end()) {
        const auto s = numbers(it->first, it->second);
        if (s.size() == 1) {
            if (!(s[0] >= -1 && s[0] <= kMaxBytes) || s[0] != std::floor(s[0])) {
                throw Error("MetaImage HeaderSize = " + it->second +
                            ": expected -1 (the data ends the file) or a byte count");
            }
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

void checkMetaImageData(const std::string& path, MetaImageHeader& header) {
    namespace fs = std::filesystem;
    if (header.dataFile == "LIST" || header.dataFile.rfind("LIST ", 0) == 0 ||
        header.dataFile.find_first_of(" %") != std::string::npos) {
        throw Error("data split over several files (ElementDataFile = " + header.dataFile +
                    ") is not supported");
    }
    // What VTK will allocate for the voxels; types whose size metaio leaves to the platform
    // (MET_LONG) are counted as 8 bytes, the most they take.
    SizeClaim claim;
    for (std::size_t d = 0; d < header.dimensions.size(); ++d) {
        claim.times(static_cast<std::uint64_t>(header.dimensions[d]),
                    d + 1 == header.dimensions.size() ? "voxels" : "");
    }
    if (header.channels > 1) {
        claim.times(static_cast<std::uint64_t>(header.channels), "channels");
    }
    const auto bytes = elementBytes(header.elementType);
    claim.times(static_cast<std::uint64_t>(bytes.value_or(8)), "bytes");
    if (const auto problem = allocationProblem(claim)) {
        throw Error(*problem);
    }

    const bool local = header.dataFile == "LOCAL";
    const fs::path dataPath =
        local ? fs::path(path) : fs::path(path).parent_path() / header.dataFile;
    // Checked before metaio opens it: a FIFO would block and /dev/zero never end.
    if (const auto problem = notARegularFile(dataPath.string())) {
        if (*problem == "file not found") {
            throw Error("data file '" + header.dataFile + "' (ElementDataFile) not found");
        }
        throw Error("data file '" + header.dataFile + "' (ElementDataFile) is " + *problem);
    }
    std::error_code ec;
    const auto fileBytes = static_cast<long long>(fs::file_size(dataPath, ec));
    long long available = fileBytes;
    if (header.headerSize > 0) {
        available -= header.headerSize;
    }
    if (local) {
        available -= static_cast<long long>(header.localDataOffset);
    }
    available = std::max(available, 0LL);
    header.dataPath = dataPath.string();
    header.dataOffset = static_cast<std::uint64_t>(fileBytes - available);
    const std::string where = local ? "" : " in '" + header.dataFile + "'";
    const std::uint64_t values = claim.value() / static_cast<std::uint64_t>(bytes.value_or(8));
    if (header.compressed) {
        if (header.compressedSize && available < *header.compressedSize) {
            throw Error("expected " + std::to_string(*header.compressedSize) +
                        " bytes of compressed voxel data" + where + ", found " +
                        std::to_string(available) + ": the file ends early");
        }
        // zlib data grows at most 1032 times (deflate's largest ratio).
        constexpr std::uint64_t kDeflateMaxRatio = 1032;
        const std::uint64_t compressed =
            static_cast<std::uint64_t>(header.compressedSize.value_or(available));
        const auto largest = checkedMultiply(compressed, kDeflateMaxRatio);
        if (largest && claim.value() > *largest) {
            throw Error("header claims " + claim.describe() + ", more than " +
                        std::to_string(kDeflateMaxRatio) + " times the " +
                        std::to_string(compressed) + " bytes of compressed voxel data" + where +
                        " (deflate's largest ratio)");
        }
        // metaio inflates until the stream ends and loops forever on a corrupt one: the
        // stream is walked here first (without storing it).
        const MappedFile file(dataPath.string());
        const std::string_view data =
            file.bytes().substr(std::min(std::size_t(header.dataOffset), file.bytes().size()));
        try {
            checkCompressedStream(data.substr(0, static_cast<std::size_t>(compressed)),
                                  claim.value(), bytes.has_value(), where);
        } catch (const Error& claimed) {
            // Lenient where the reference reader is: VTK opens a file whose CompressedDataSize
            // cuts the stream short when the rest of the file completes it. A stream that is
            // broken anyway gets the error for the size the header claims.
            if (!header.compressedSize || available <= *header.compressedSize)
                throw;
            std::uint64_t length = 0;
            try {
                length = checkCompressedStream(data, claim.value(), bytes.has_value(), where);
            } catch (const Error&) {
                throw claimed;
            }
            header.compressedSizeFound = static_cast<long long>(length);
        }
        return;
    }
    if (!header.binary) {
        // Text voxels take at least one character each.
        if (values > static_cast<std::uint64_t>(available)) {
            throw Error("header claims " + std::to_string(values) + " values as text" + where +
                        ", but the data holds only " + std::to_string(available) +
                        " bytes (each value needs at least one)");
        }
        return;
    }
    if (!bytes) {
        return;
    }
    const auto expected = static_cast<long long>(claim.value());
    if (available < expected) {
        throw Error("expected " + std::to_string(expected) + " bytes of voxel data" + where +
                    ", found " + std::to_string(available) + ": the file ends early");
    }
}

std::vector<std::uint8_t> inflateMetaImageData(const MetaImageHeader& header, std::uint64_t bytes) {
    const long long length = header.compressedSizeFound.value_or(0);
    const MappedFile file(header.dataPath);
    const std::string_view data = file.bytes();
    if (header.dataOffset + static_cast<std::uint64_t>(length) > data.size())
        throw Error("the compressed voxel data ends early");
    std::vector<std::uint8_t> voxels =
        inflateExactly(reinterpret_cast<const std::uint8_t*>(data.data()) + header.dataOffset,
                       static_cast<std::size_t>(length), static_cast<std::size_t>(bytes), "zlib");
    const std::size_t size = static_cast<std::size_t>(elementBytes(header.elementType).value_or(1));
    if (header.bigEndian != (std::endian::native == std::endian::big) && size > 1) {
        for (std::size_t i = 0; i + size <= voxels.size(); i += size)
            std::reverse(voxels.begin() + std::ptrdiff_t(i),
                         voxels.begin() + std::ptrdiff_t(i + size));
    }
    return voxels;
}

}  // namespace strata
