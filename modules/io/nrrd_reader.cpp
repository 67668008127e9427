#include "nrrd_reader.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <vector>

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

#include "core/error.h"
#include "core/limits.h"
#include "core/strings.h"
#include "reader_support.h"
#include "volume_reader.h"

namespace strata {
namespace {

using ScalarType = RawScalar;

std::optional<ScalarType> typeFromName(const std::string& name) {
    static const std::map<std::string, ScalarType> names = {
        {"signed char", ScalarType::Int8},
        {"int8", ScalarType::Int8},
        {"int8_t", ScalarType::Int8},
        {"uchar", ScalarType::UInt8},
        {"unsigned char", ScalarType::UInt8},
        {"uint8", ScalarType::UInt8},
        {"uint8_t", ScalarType::UInt8},
        {"short", ScalarType::Int16},
        {"short int", ScalarType::Int16},
        {"signed short", ScalarType::Int16},
        {"signed short int", ScalarType::Int16},
        {"int16", ScalarType::Int16},
        {"int16_t", ScalarType::Int16},
        {"ushort", ScalarType::UInt16},
        {"unsigned short", ScalarType::UInt16},
        {"unsigned short int", ScalarType::UInt16},
        {"uint16", ScalarType::UInt16},
        {"uint16_t", ScalarType::UInt16},
        {"int", ScalarType::Int32},
        {"signed int", ScalarType::Int32},
        {"int32", ScalarType::Int32},
        {"int32_t", ScalarType::Int32},
        {"uint", ScalarType::UInt32},
        {"unsigned int", ScalarType::UInt32},
        {"uint32", ScalarType::UInt32},
        {"uint32_t", ScalarType::UInt32},
        {"longlong", ScalarType::Int64},
        {"long long", ScalarType::Int64},
        {"long long int", ScalarType::Int64},
        {"signed long long", ScalarType::Int64},
        {"signed long long int", ScalarType::Int64},
        {"int64", ScalarType::Int64},
        {"int64_t", ScalarType::Int64},
        {"ulonglong", ScalarType::UInt64},
        {"unsigned long long", ScalarType::UInt64},
        {"unsigned long long int", ScalarType::UInt64},
        {"uint64", ScalarType::UInt64},
        {"uint64_t", ScalarType::UInt64},
        {"float", ScalarType::Float},
        {"double", ScalarType::Double},
    };
    const auto it = names.find(name);
    if (it == names.end())
        return std::nullopt;
    return it->second;
}

// Every field of the NRRD format (with its alternative spellings); those Strata does not need
// are accepted and ignored, anything else is a typo worth an error.
const std::set<std::string>& knownFields() {
    static const std::set<std::string> fields = {"dimension",
                                                 "type",
                                                 "encoding",
                                                 "endian",
                                                 "content",
                                                 "min",
                                                 "max",
                                                 "oldmin",
                                                 "old min",
                                                 "oldmax",
                                                 "old max",
                                                 "datafile",
                                                 "data file",
                                                 "lineskip",
                                                 "line skip",
                                                 "byteskip",
                                                 "byte skip",
                                                 "number",
                                                 "sampleunits",
                                                 "sample units",
                                                 "sizes",
                                                 "spacings",
                                                 "thicknesses",
                                                 "axismins",
                                                 "axis mins",
                                                 "axismaxs",
                                                 "axis maxs",
                                                 "centers",
                                                 "centerings",
                                                 "labels",
                                                 "units",
                                                 "kinds",
                                                 "space",
                                                 "space dimension",
                                                 "space units",
                                                 "space origin",
                                                 "space directions",
                                                 "measurement frame",
                                                 "blocksize",
                                                 "block size"};
    return fields;
}

std::string trim(std::string_view s) {
    const auto begin = s.find_first_not_of(" \t\r");
    if (begin == std::string_view::npos)
        return "";
    const auto end = s.find_last_not_of(" \t\r");
    return std::string(s.substr(begin, end - begin + 1));
}

struct Header {
    std::map<std::string, std::pair<std::string, std::size_t>> fields;  // value, line
    std::size_t dataOffset = 0;  // attached data: first byte after the blank line
    std::size_t lines = 0;       // the blank line ending the header (attached data follows it)
};

Header parseHeader(const std::string& text, const VolumeFileContext& context, bool detached) {
    Header header;
    TextScanner scanner(text);
    std::string_view line;
    if (!scanner.nextLine(line) || line.size() != 8 || line.substr(0, 7) != "NRRD000" ||
        line[7] < '1' || line[7] > '5') {
        throw context.failAt(1, "not a NRRD file (it must start with NRRD0001 to NRRD0005)");
    }
    bool ended = false;
    while (scanner.nextLine(line)) {
        const std::size_t n = scanner.line();
        if (line.empty()) {
            ended = true;
            break;
        }
        if (line.front() == '#')
            continue;
        if (line.find(":=") != std::string_view::npos)
            continue;  // key/value pairs: not ours
        const auto colon = line.find(": ");
        if (colon == std::string_view::npos) {
            throw context.failAt(n, "expected 'field: value', got " + quoteToken(line));
        }
        const std::string name = std::string(line.substr(0, colon));
        if (!knownFields().count(name)) {
            throw context.failAt(n, "unknown NRRD field '" + name + "'");
        }
        if (header.fields.count(name))
            throw context.failAt(n, "field '" + name + "' given twice");
        header.fields[name] = {trim(line.substr(colon + 2)), n};
    }
    if (!ended && !detached) {
        throw context.fail(
            "the header does not end with a blank line, so there is no attached "
            "data (a detached header is named .nhdr and has 'data file')");
    }
    header.dataOffset = scanner.offset();
    header.lines = scanner.line();
    return header;
}

const std::pair<std::string, std::size_t>* find(const Header& h,
                                                std::initializer_list<const char*> names) {
    for (const char* name : names) {
        const auto it = h.fields.find(name);
        if (it != h.fields.end())
            return &it->second;
    }
    return nullptr;
}

std::vector<long long> integers(const std::pair<std::string, std::size_t>& f,
                                const std::string& what, const VolumeFileContext& context) {
    std::vector<long long> out;
    for (std::string_view w : splitWords(f.first)) {
        long long v;
        if (!parseInteger(w, v)) {
            throw context.failAt(f.second, what + ": expected whole numbers, got " + quoteToken(w));
        }
        out.push_back(v);
    }
    return out;
}

// "(1,0,0)" -> vector; "none" -> nullopt.
std::vector<std::optional<glm::dvec3>> directions(const std::pair<std::string, std::size_t>& f,
                                                  const VolumeFileContext& context) {
    std::vector<std::optional<glm::dvec3>> out;
    const std::string& s = f.first;
    std::size_t i = 0;
    while (i < s.size()) {
        if (s[i] == ' ' || s[i] == '\t') {
            ++i;
        } else if (s.compare(i, 4, "none") == 0) {
            out.emplace_back(std::nullopt);
            i += 4;
        } else if (s[i] == '(') {
            const std::size_t close = s.find(')', i);
            if (close == std::string::npos) {
                throw context.failAt(f.second, "a vector without its closing ')'");
            }
            std::string inner = s.substr(i + 1, close - i - 1);
            std::replace(inner.begin(), inner.end(), ',', ' ');
            const auto words = splitWords(inner);
            glm::dvec3 v(0.0);
            if (words.size() != 3) {
                throw context.failAt(f.second,
                                     "expected vectors of 3 numbers (space dimension 3), got " +
                                         quoteToken(s.substr(i, close - i + 1)));
            }
            for (int k = 0; k < 3; ++k) {
                if (!parseNumber(words[static_cast<std::size_t>(k)], v[k])) {
                    throw context.failAt(f.second,
                                         "expected a number in the vector, got " +
                                             quoteToken(words[static_cast<std::size_t>(k)]));
                }
            }
            out.emplace_back(v);
            i = close + 1;
        } else {
            throw context.failAt(f.second,
                                 "expected '(x,y,z)' or 'none', got " + quoteToken(s.substr(i)));
        }
    }
    return out;
}

bool isSpatialKind(const std::string& kind) {
    return kind == "domain" || kind == "space";
}

}  // namespace

bool nrrdSupportsGzip() {
#ifdef STRATA_HAVE_ZLIB
    return true;
#else
    return false;
#endif
}

namespace {

// part null: the whole volume. *part with headerOnly: the grid without voxels; else the voxels
// of part->box alone. In part mode, returns null for data that cannot be read in part (text
// or gzip encoding, a line skip, a header beyond 16 MiB).
struct NrrdPart {
    bool headerOnly = false;
    VoxelBox box;
};

// The header and what follows it up to the first blank line (a piece read needs no more);
// nullopt when no blank line comes within 16 MiB, where the whole file is read instead.
std::optional<std::string> readHeaderText(const VolumeFileContext& context) {
    std::ifstream in(context.path, std::ios::binary);
    if (!in)
        throw context.fail("cannot open the file");
    std::string text;
    char chunk[65536];
    while (text.size() < (std::size_t(16) << 20)) {
        in.read(chunk, sizeof(chunk));
        const std::size_t got = std::size_t(in.gcount());
        const std::size_t from = text.size() > 2 ? text.size() - 2 : 0;
        text.append(chunk, got);
        const std::size_t end = text.find("\n\n", from);
        const std::size_t endCr = text.find("\n\r\n", from);
        if (end != std::string::npos || endCr != std::string::npos || got < sizeof(chunk))
            return text;
    }
    return std::nullopt;
}

// The voxels of part.box of raw data (or the grid alone), read row by row with seeks, so that
// nothing else of the file is read. Null where the whole reader must decide (not raw, a line
// skip, a data file it would refuse, data shorter than the header says): it gives the error.
std::shared_ptr<Volume> readNrrdPiece(Volume& geometry, const Header& header,
                                      const VolumeFileContext& context, bool headerOnly,
                                      const VoxelBox& box, ScalarType type,
                                      std::size_t bytesPerValue, bool swap, bool raw,
                                      long long byteSkip, bool detached) {
    if (!raw)
        return nullptr;
    geometry.format = rawScalarVoxelFormat(type);
    if (headerOnly)
        return std::make_shared<Volume>(geometry);
    std::string dataPath = context.path;
    std::uint64_t offset = header.dataOffset;
    if (const auto* f = find(header, {"data file", "datafile"})) {
        const std::string& name = f->first;
        if (name.rfind("LIST", 0) == 0 || name.find('%') != std::string::npos)
            return nullptr;
        const std::filesystem::path p(name);
        dataPath =
            (p.is_absolute() ? p : std::filesystem::path(context.path).parent_path() / p).string();
        if (notARegularFile(dataPath))
            return nullptr;
        offset = 0;
    } else if (detached) {
        return nullptr;
    }
    std::error_code error;
    const std::uint64_t fileSize = std::filesystem::file_size(dataPath, error);
    if (error)
        return nullptr;
    std::uint64_t expected = bytesPerValue;
    for (const std::uint64_t f :
         {std::uint64_t(geometry.dimensions.x), std::uint64_t(geometry.dimensions.y),
          std::uint64_t(geometry.dimensions.z), std::uint64_t(geometry.components)}) {
        if (__builtin_mul_overflow(expected, f, &expected))
            return nullptr;
    }
    std::uint64_t start = 0;
    if (byteSkip == -1) {
        if (fileSize < expected)
            return nullptr;
        start = fileSize - expected;
    } else {
        start = offset + std::uint64_t(byteSkip);
        if (start > fileSize || fileSize - start < expected)
            return nullptr;
    }
    // Statistics and messages name the header the user gave.
    return readRawPiece(geometry, dataPath, start, type, swap, box, context);
}

std::shared_ptr<Volume> readNrrdFile(const std::string& path, const std::string& field,
                                     const std::string& who, const NrrdPart* part = nullptr) {
    const VolumeFileContext context{path, who};
    std::string text;
    if (part) {
        auto header = readHeaderText(context);
        if (!header)
            return nullptr;
        text = std::move(*header);
    } else {
        text = context.readText();
    }
    const bool detached = lowerExtension(path) == ".nhdr";
    const Header header = parseHeader(text, context, detached);
    auto required = [&](const char* name) -> const std::pair<std::string, std::size_t>& {
        const auto* f = find(header, {name});
        if (!f)
            throw context.fail(std::string("the header has no '") + name + "' field");
        return *f;
    };

    const auto& typeField = required("type");
    const auto type = typeFromName(typeField.first);
    if (!type) {
        throw context.failAt(typeField.second, "unknown type '" + typeField.first + "'");
    }
    const auto& dimensionField = required("dimension");
    const auto dimensionValues = integers(dimensionField, "dimension", context);
    if (dimensionValues.size() != 1 || dimensionValues[0] < 1 || dimensionValues[0] > 4) {
        throw context.failAt(dimensionField.second,
                             "dimension must be 1 to 4, got '" + dimensionField.first + "'");
    }
    const std::size_t dimension = static_cast<std::size_t>(dimensionValues[0]);
    const auto& sizesField = required("sizes");
    const auto sizes = integers(sizesField, "sizes", context);
    if (sizes.size() != dimension) {
        throw context.failAt(sizesField.second, "sizes has " + std::to_string(sizes.size()) +
                                                    " entries, dimension is " +
                                                    std::to_string(dimension));
    }
    for (long long s : sizes) {
        if (s < 1 || s > (1 << 20)) {
            throw context.failAt(sizesField.second, "invalid size " + std::to_string(s));
        }
    }

    // Which axes are spatial: from the space directions ('none' marks the others), else from
    // the kinds, else all but a leading fourth axis.
    std::vector<bool> spatial(dimension, true);
    std::vector<std::optional<glm::dvec3>> dirs;
    if (const auto* f = find(header, {"space dimension"})) {
        if (f->first != "3") {
            throw context.failAt(f->second,
                                 "space dimension " + f->first + " is not supported (3)");
        }
    }
    if (const auto* f = find(header, {"space directions"})) {
        dirs = directions(*f, context);
        if (dirs.size() != dimension) {
            throw context.failAt(f->second, "space directions has " + std::to_string(dirs.size()) +
                                                " entries, dimension is " +
                                                std::to_string(dimension));
        }
        for (std::size_t a = 0; a < dimension; ++a)
            spatial[a] = dirs[a].has_value();
    } else if (const auto* k = find(header, {"kinds"})) {
        const auto words = splitWords(k->first);
        if (words.size() != dimension) {
            throw context.failAt(k->second, "kinds has " + std::to_string(words.size()) +
                                                " entries, dimension is " +
                                                std::to_string(dimension));
        }
        for (std::size_t a = 0; a < dimension; ++a) {
            const std::string kind(words[a]);
            if (kind == "time") {
                throw context.failAt(k->second, "time axes are not supported (one volume only)");
            }
            spatial[a] = isSpatialKind(kind) || kind == "???" || kind == "none";
        }
    } else if (dimension == 4) {
        spatial[0] = false;
    }
    int components = 1;
    std::vector<std::size_t> spatialAxes;
    for (std::size_t a = 0; a < dimension; ++a) {
        if (spatial[a]) {
            spatialAxes.push_back(a);
        } else if (a == 0 && sizes[0] <= 4) {
            components = static_cast<int>(sizes[0]);
        } else {
            throw context.failAt(sizesField.second,
                                 "only the first axis may be non-spatial, with 1 to 4 components");
        }
    }
    if (spatialAxes.empty() || spatialAxes.size() > 3) {
        throw context.failAt(dimensionField.second, std::to_string(spatialAxes.size()) +
                                                        " spatial axes (1 to 3 supported)");
    }

    auto volume = std::make_shared<Volume>();
    volume->components = components;
    volume->fieldName = "values";
    selectField({"values"}, field, context);
    glm::ivec3 dims(1);
    glm::dmat3 axes(1.0);
    std::optional<std::vector<double>> spacings;
    if (const auto* f = find(header, {"spacings"})) {
        spacings.emplace();
        for (std::string_view w : splitWords(f->first)) {
            double v;
            if (!parseNumber(w, v)) {
                throw context.failAt(f->second,
                                     "spacings: expected numbers or nan, got " + quoteToken(w));
            }
            spacings->push_back(v);
        }
        if (spacings->size() != dimension) {
            throw context.failAt(f->second, "spacings has " + std::to_string(spacings->size()) +
                                                " entries, dimension is " +
                                                std::to_string(dimension));
        }
    }
    std::size_t axesLine = sizesField.second;
    for (std::size_t s = 0; s < spatialAxes.size(); ++s) {
        const std::size_t a = spatialAxes[s];
        dims[static_cast<int>(s)] = static_cast<int>(sizes[a]);
        if (!dirs.empty()) {
            axes[static_cast<int>(s)] = *dirs[a];
            axesLine = find(header, {"space directions"})->second;
        } else {
            const double spacing = spacings && std::isfinite((*spacings)[a]) ? (*spacings)[a] : 1.0;
            glm::dvec3 axis(0.0);
            axis[static_cast<int>(s)] = spacing;
            axes[static_cast<int>(s)] = axis;
        }
    }
    volume->dimensions = dims;
    if (const auto* f = find(header, {"space origin"})) {
        const auto origin = directions(*f, context);
        if (origin.size() != 1 || !origin[0]) {
            throw context.failAt(f->second, "expected '(x,y,z)', got '" + f->first + "'");
        }
        volume->origin = *origin[0];
    }
    setVolumeAxes(*volume, axes, context, axesLine);

    const auto& encodingField = required("encoding");
    const std::string& encoding = encodingField.first;
    enum class Encoding { Raw, Text, Gzip } enc;
    if (encoding == "raw") {
        enc = Encoding::Raw;
    } else if (encoding == "txt" || encoding == "text" || encoding == "ascii") {
        enc = Encoding::Text;
    } else if (encoding == "gzip" || encoding == "gz") {
        if (!nrrdSupportsGzip()) {
            throw context.failAt(encodingField.second,
                                 "gzip encoding needs zlib, which this build "
                                 "of Strata lacks (use raw or text)");
        }
        enc = Encoding::Gzip;
    } else if (encoding == "bzip2" || encoding == "bz2" || encoding == "hex") {
        throw context.failAt(encodingField.second,
                             "encoding '" + encoding + "' is not supported (raw, text, gzip)");
    } else {
        throw context.failAt(encodingField.second, "unknown encoding '" + encoding + "'");
    }
    const std::size_t bytesPerValue = rawScalarBytes(*type);
    bool swap = false;
    if (enc != Encoding::Text && bytesPerValue > 1) {
        const auto* f = find(header, {"endian"});
        if (!f)
            throw context.fail("the header has no 'endian' field (needed for " + typeField.first +
                               " " + encoding + " data)");
        if (f->first != "little" && f->first != "big") {
            throw context.failAt(f->second, "endian must be little or big, got '" + f->first + "'");
        }
        constexpr bool hostLittle = std::endian::native == std::endian::little;
        swap = (f->first == "little") != hostLittle;
    }
    long long lineSkip = 0, byteSkip = 0;
    if (const auto* f = find(header, {"line skip", "lineskip"})) {
        const auto v = integers(*f, "line skip", context);
        if (v.size() != 1 || v[0] < 0)
            throw context.failAt(f->second, "line skip must be 0 or more");
        lineSkip = v[0];
    }
    if (const auto* f = find(header, {"byte skip", "byteskip"})) {
        const auto v = integers(*f, "byte skip", context);
        if (v.size() != 1 || v[0] < -1)
            throw context.failAt(f->second, "byte skip must be -1 or more");
        byteSkip = v[0];
        if (byteSkip == -1 && enc != Encoding::Raw) {
            throw context.failAt(f->second, "byte skip -1 is only allowed for raw data");
        }
    }

    if (part)
        return readNrrdPiece(*volume, header, context, part->headerOnly, part->box, *type,
                             bytesPerValue, swap, enc == Encoding::Raw && lineSkip == 0, byteSkip,
                             detached);
    // Where the data is: after the header, or in the file 'data file' names.
    std::string dataText;
    const std::string* data = &text;
    std::size_t offset = header.dataOffset;
    std::string dataPath = path;
    std::size_t firstLine = header.lines + 1;
    if (const auto* f = find(header, {"data file", "datafile"})) {
        const std::string& name = f->first;
        if (name.rfind("LIST", 0) == 0 || name.find('%') != std::string::npos) {
            throw context.failAt(f->second, "data split over several files is not supported");
        }
        const std::filesystem::path p(name);
        dataPath = (p.is_absolute() ? p : std::filesystem::path(path).parent_path() / p).string();
        // Checked before it is opened: a FIFO would block and /dev/zero never end.
        if (const auto problem = notARegularFile(dataPath)) {
            if (*problem == "file not found") {
                throw context.failAt(f->second, "cannot open the data file '" + dataPath + "'");
            }
            throw context.failAt(f->second, "the data file '" + dataPath + "' is " + *problem);
        }
        try {
            dataText = TextScanner::readFile(dataPath);
        } catch (const Error& e) {
            throw context.failAt(f->second,
                                 "cannot read the data file '" + dataPath + "': " + e.what());
        }
        data = &dataText;
        offset = 0;
        firstLine = 1;
    } else if (detached) {
        throw context.fail("a detached header (.nhdr) needs a 'data file' field");
    }
    for (long long i = 0; i < lineSkip; ++i) {
        const std::size_t end = data->find('\n', offset);
        if (end == std::string::npos) {
            throw context.fail("line skip " + std::to_string(lineSkip) +
                               " runs past the end of the data");
        }
        offset = end + 1;
        ++firstLine;
    }

    // Each size is at most 2^20, but their product times the value size can still pass 2^64:
    // every size below is computed from checked claims, never by wrapping multiplication.
    SizeClaim valueClaim;
    for (std::size_t a = 0; a < dimension; ++a) {
        valueClaim.times(static_cast<std::uint64_t>(sizes[a]), a + 1 == dimension ? "values" : "");
    }
    SizeClaim fileBytes = valueClaim;
    fileBytes.times(bytesPerValue, "bytes");
    const bool keepsType =
        *type == ScalarType::UInt8 || *type == ScalarType::UInt16 || *type == ScalarType::Float;
    SizeClaim memoryBytes = valueClaim;
    memoryBytes.times(enc == Encoding::Text || !keepsType ? sizeof(float) : bytesPerValue, "bytes");
    if (fileBytes.overflows()) {
        throw context.failAt(sizesField.second, *allocationProblem(fileBytes));
    }
    const std::size_t values = static_cast<std::size_t>(valueClaim.value());
    const std::size_t expected = static_cast<std::size_t>(fileBytes.value());
    const std::size_t available = data->size() > offset ? data->size() - offset : 0;
    std::vector<std::uint8_t> raw;
    const std::uint8_t* bytes = nullptr;
    if (enc == Encoding::Text) {
        const VolumeFileContext dataContext{dataPath, who};
        TextScanner scanner(std::string_view(*data).substr(offset), firstLine);
        // A claim beyond the data's length fails before anything is allocated for it.
        checkTextClaim(scanner, values, available, dataContext);
        checkAllocation(memoryBytes, context);
        std::vector<float> floats(values);
        readTextValues(scanner, values, floats.data(), dataContext);
        volume->format = VoxelFormat::Float32;
        volume->bytes.resize(values * sizeof(float));
        std::memcpy(volume->bytes.data(), floats.data(), volume->bytes.size());
        finishVolume(*volume, context);
        return volume;
    }
    if (enc == Encoding::Raw) {
        std::size_t start = offset;
        if (byteSkip == -1) {
            if (available < expected) {
                throw context.fail("the raw data holds " + std::to_string(available) +
                                   " bytes, expected " + std::to_string(expected) +
                                   " (the file is truncated)");
            }
            start = data->size() - expected;
        } else {
            const std::size_t skip = static_cast<std::size_t>(byteSkip);
            const std::size_t left = available > skip ? available - skip : 0;
            if (left < expected) {
                throw context.fail("the raw data holds " + std::to_string(left) +
                                   " bytes, expected " + std::to_string(expected) +
                                   " (the file is truncated)");
            }
            start = offset + skip;
        }
        checkAllocation(memoryBytes, context);
        bytes = reinterpret_cast<const std::uint8_t*>(data->data()) + start;
    } else {
#ifdef STRATA_HAVE_ZLIB
        const std::size_t skip = static_cast<std::size_t>(byteSkip);
        const auto inflated = checkedAdd(expected, skip);
        if (!inflated) {
            throw context.fail("byte skip " + std::to_string(skip) + " is too large");
        }
        // Deflate turns at most 2 bits into 258 bytes, so gzip data cannot grow more than 1032
        // times: a claim beyond that is refused before the buffer is allocated.
        constexpr std::uint64_t kDeflateMaxRatio = 1032;
        const auto largest = checkedMultiply(available, kDeflateMaxRatio);
        if (largest && *inflated > *largest) {
            throw context.fail("header claims " + fileBytes.describe() + ", more than " +
                               std::to_string(kDeflateMaxRatio) + " times the " +
                               std::to_string(available) +
                               " bytes of gzip data (deflate's largest ratio)");
        }
        if (skip == 0) {
            checkAllocation(fileBytes, context);
        } else {
            checkAllocation(SizeClaim().times(*inflated, "bytes (data and byte skip)"), context);
        }
        checkAllocation(memoryBytes, context);
        try {
            raw = inflateExactly(reinterpret_cast<const std::uint8_t*>(data->data()) + offset,
                                 available, *inflated, "gzip");
        } catch (const Error& e) {
            throw context.fail(e.what());
        }
        bytes = raw.data() + skip;
#endif
    }

    if (keepsType) {
        volume->format = *type == ScalarType::UInt8    ? VoxelFormat::UInt8
                         : *type == ScalarType::UInt16 ? VoxelFormat::UInt16
                                                       : VoxelFormat::Float32;
        volume->bytes.assign(bytes, bytes + expected);
        if (swap) {
            for (std::size_t i = 0; i < expected; i += bytesPerValue) {
                std::reverse(
                    volume->bytes.begin() + static_cast<std::ptrdiff_t>(i),
                    volume->bytes.begin() + static_cast<std::ptrdiff_t>(i + bytesPerValue));
            }
        }
    } else {
        // Signed, 32- and 64-bit integers and doubles become float32, as in the VTK reader.
        volume->format = VoxelFormat::Float32;
        volume->bytes.resize(values * sizeof(float));
        for (std::size_t i = 0; i < values; ++i) {
            const float f =
                static_cast<float>(loadRawScalar(bytes + i * bytesPerValue, *type, swap));
            std::memcpy(volume->bytes.data() + i * sizeof(float), &f, sizeof(float));
        }
    }
    finishVolume(*volume, context);
    return volume;
}

}  // namespace

std::shared_ptr<Volume> readNrrd(const std::string& path, const std::string& field,
                                 const std::string& who) {
    return guardAllocations(path, who, [&] { return readNrrdFile(path, field, who); });
}

std::shared_ptr<Volume> readNrrdPart(const std::string& path, const std::string& field,
                                     const std::string& who, const VoxelBox* box) {
    NrrdPart part;
    part.headerOnly = box == nullptr;
    if (box)
        part.box = *box;
    return guardAllocations(path, who, [&] { return readNrrdFile(path, field, who, &part); });
}

}  // namespace strata
