#include "volume_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <mutex>

#include "core/logging.h"
#include "core/strings.h"
#include "cube_reader.h"
#include "format_registry.h"
#include "nrrd_reader.h"
#include "opendx_reader.h"
#include "reader_support.h"
#include "slc_reader.h"
#include "vtk_volume_reader.h"

namespace strata {

Error VolumeFileContext::fail(const std::string& what) const {
    return Error(who + ": '" + path + "': " + what);
}

Error VolumeFileContext::failAt(std::size_t line, const std::string& what) const {
    return fail("line " + std::to_string(line) + ": " + what);
}

std::string VolumeFileContext::readText() const {
    try {
        return TextScanner::readFile(path);
    } catch (const Error& e) {
        throw fail(e.what());
    }
}

void setVolumeAxes(Volume& volume, const glm::dmat3& axes, const VolumeFileContext& context,
                   std::size_t line) {
    for (int c = 0; c < 3; ++c) {
        const double length = glm::length(axes[c]);
        if (!std::isfinite(length) || length == 0.0) {
            throw context.failAt(line, "grid axis " + std::to_string(c + 1) + " (" +
                                           formatNumber(axes[c].x) + ", " +
                                           formatNumber(axes[c].y) + ", " +
                                           formatNumber(axes[c].z) + ") has no length");
        }
        volume.spacing[c] = length;
        volume.orientation[c] = axes[c] / length;
    }
    const double det = glm::determinant(volume.orientation);
    if (!std::isfinite(det) || std::abs(det) < 1e-9) {
        throw context.failAt(line, "the grid axes are parallel (they span no volume)");
    }
}

void finishVolume(Volume& volume, const VolumeFileContext& context) {
    volume.validate(context.who);
    volume.updateStatistics();
    if (volume.nonFiniteCount > 0) {
        Log::warn(context.who, "'" + context.path + "': " + std::to_string(volume.nonFiniteCount) +
                                   " voxels are NaN or Inf; they are treated as empty");
    }
}

std::size_t rawScalarBytes(RawScalar type) {
    switch (type) {
        case RawScalar::Int8:
        case RawScalar::UInt8:
            return 1;
        case RawScalar::Int16:
        case RawScalar::UInt16:
            return 2;
        case RawScalar::Int32:
        case RawScalar::UInt32:
        case RawScalar::Float:
            return 4;
        case RawScalar::Int64:
        case RawScalar::UInt64:
        case RawScalar::Double:
            return 8;
    }
    return 1;
}

VoxelFormat rawScalarVoxelFormat(RawScalar type) {
    return type == RawScalar::UInt8    ? VoxelFormat::UInt8
           : type == RawScalar::UInt16 ? VoxelFormat::UInt16
                                       : VoxelFormat::Float32;
}

namespace {

template <typename T>
T load(const std::uint8_t* p, bool swap) {
    std::uint8_t b[sizeof(T)];
    std::memcpy(b, p, sizeof(T));
    if (swap)
        std::reverse(b, b + sizeof(T));
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
}

// Reads `count` bytes at `offset` of an open file; throws when the file is shorter.
void readAt(std::ifstream& in, std::uint64_t offset, std::uint8_t* out, std::size_t count,
            const VolumeFileContext& context) {
    in.seekg(std::streamoff(offset));
    in.read(reinterpret_cast<char*>(out), std::streamsize(count));
    if (!in || std::size_t(in.gcount()) != count)
        throw context.fail("cannot read " + std::to_string(count) + " bytes at offset " +
                           std::to_string(offset));
}

}  // namespace

double loadRawScalar(const std::uint8_t* p, RawScalar type, bool swap) {
    switch (type) {
        case RawScalar::Int8:
            return load<std::int8_t>(p, false);
        case RawScalar::UInt8:
            return load<std::uint8_t>(p, false);
        case RawScalar::Int16:
            return load<std::int16_t>(p, swap);
        case RawScalar::UInt16:
            return load<std::uint16_t>(p, swap);
        case RawScalar::Int32:
            return load<std::int32_t>(p, swap);
        case RawScalar::UInt32:
            return load<std::uint32_t>(p, swap);
        case RawScalar::Int64:
            return static_cast<double>(load<std::int64_t>(p, swap));
        case RawScalar::UInt64:
            return static_cast<double>(load<std::uint64_t>(p, swap));
        case RawScalar::Float:
            return load<float>(p, swap);
        case RawScalar::Double:
            return load<double>(p, swap);
    }
    return 0;
}

std::shared_ptr<Volume> readRawPiece(const Volume& grid, const std::string& dataPath,
                                     std::uint64_t start, RawScalar type, bool swap,
                                     const VoxelBox& box, const VolumeFileContext& context) {
    auto piece = std::make_shared<Volume>(grid.pieceGrid(box));
    piece->format = rawScalarVoxelFormat(type);
    const VolumeFileContext data{dataPath, context.who};
    std::ifstream in(dataPath, std::ios::binary);
    if (!in)
        throw data.fail("cannot open the file");
    const bool keepsType =
        type == RawScalar::UInt8 || type == RawScalar::UInt16 || type == RawScalar::Float;
    const std::size_t bytesPerValue = rawScalarBytes(type);
    const glm::ivec3 d = grid.dimensions, n = piece->dimensions;
    const std::size_t values = std::size_t(n.x) * std::size_t(grid.components);
    const std::size_t outBytes = voxelFormatBytes(piece->format);
    piece->bytes.resize(piece->voxelCount() * std::size_t(grid.components) * outBytes);
    std::vector<std::uint8_t> row(values * bytesPerValue);
    std::uint8_t* out = piece->bytes.data();
    for (int z = box.lo.z; z <= box.hi.z; ++z) {
        for (int y = box.lo.y; y <= box.hi.y; ++y, out += values * outBytes) {
            const std::uint64_t first =
                (std::uint64_t(z) * std::uint64_t(d.y) + std::uint64_t(y)) * std::uint64_t(d.x) +
                std::uint64_t(box.lo.x);
            readAt(in, start + first * std::uint64_t(grid.components) * bytesPerValue, row.data(),
                   row.size(), data);
            if (keepsType) {
                std::memcpy(out, row.data(), row.size());
                if (swap) {
                    for (std::size_t i = 0; i < row.size(); i += bytesPerValue)
                        std::reverse(out + i, out + i + bytesPerValue);
                }
            } else {
                for (std::size_t i = 0; i < values; ++i) {
                    const float f = static_cast<float>(
                        loadRawScalar(row.data() + i * bytesPerValue, type, swap));
                    std::memcpy(out + i * sizeof(float), &f, sizeof(float));
                }
            }
        }
    }
    finishVolume(*piece, context);
    return piece;
}

void readTextValues(TextScanner& scanner, std::size_t count, float* out,
                    const VolumeFileContext& context) {
    std::string_view token;
    for (std::size_t i = 0; i < count; ++i) {
        if (!scanner.next(token)) {
            throw context.failAt(scanner.lineAhead(), "the file ends after " + std::to_string(i) +
                                                          " of " + std::to_string(count) +
                                                          " values");
        }
        double value;
        if (!parseNumber(token, value)) {
            throw context.failAt(scanner.line(), "expected a number, got " + quoteToken(token));
        }
        // Beyond float's range a value becomes +-Inf and is then counted as non-finite.
        if (out)
            out[i] = static_cast<float>(value);
    }
}

void checkTextClaim(TextScanner scanner, std::uint64_t values, std::size_t bytesLeft,
                    const VolumeFileContext& context) {
    if (values <= bytesLeft) {
        return;
    }
    readTextValues(scanner, static_cast<std::size_t>(values), nullptr, context);
    // Unreachable: fewer bytes than values cannot hold them all.
    throw context.fail("header claims " + std::to_string(values) + " values, the text holds " +
                       std::to_string(bytesLeft) + " bytes");
}

std::size_t selectField(const std::vector<std::string>& fields, const std::string& field,
                        const VolumeFileContext& context) {
    if (field.empty())
        return 0;
    const auto it = std::find(fields.begin(), fields.end(), field);
    if (it == fields.end()) {
        throw context.fail("field '" + field + "' not found (fields: " + joinList(fields) + ")");
    }
    return static_cast<std::size_t>(it - fields.begin());
}

namespace {

FormatRegistry<VolumeFormatInfo>& formatRegistry() {
    // Never destroyed: modules may read it at exit. The built-in formats: adding one is one
    // entry here (or VolumeFormats::add from a module).
    static auto* instance = new FormatRegistry<VolumeFormatInfo>(
        "volume format", "reader", "read",
        {
            {"VTK", vtkVolumeExtensions(),
             "VTK legacy structured points, VTK XML image data and grids "
             "(resampled), MetaImage, .pvti/.vtm/.pvd",
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                SeriesInfo* series) { return readVtkVolume(path, options, who, series); },
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                const VoxelBox* box) { return readVtkVolumePart(path, options, who, box); }},
            {"OpenDX",
             {".dx"},
             "OpenDX regular grids as APBS and VMD write them",
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                SeriesInfo*) { return readOpenDx(path, options.field, who); }},
            {"Gaussian cube",
             {".cube"},
             "Gaussian cube files (densities, orbitals)",
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                SeriesInfo*) { return readCube(path, options.field, who); }},
            {"NRRD",
             {".nrrd", ".nhdr"},
             "NRRD, attached or detached header",
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                SeriesInfo*) { return readNrrd(path, options.field, who); },
             [](const std::string& path, const VolumeReadOptions& options, const std::string& who,
                const VoxelBox* box) { return readNrrdPart(path, options.field, who, box); }},
            {"SLC",
             {".slc"},
             "VolVis SLC volumes (8-bit, raw or run-length encoded slices)",
             [](const std::string& path, const VolumeReadOptions&, const std::string& who,
                SeriesInfo*) { return readSlc(path, who); }},
        });
    return *instance;
}

}  // namespace

void VolumeFormats::add(VolumeFormatInfo info) {
    const bool hasReader = static_cast<bool>(info.read);
    formatRegistry().add(std::move(info), hasReader);
}

std::vector<VolumeFormatInfo> VolumeFormats::all() {
    return formatRegistry().all();
}

std::optional<VolumeFormatInfo> VolumeFormats::forExtension(const std::string& extension) {
    return formatRegistry().forExtension(extension);
}

std::vector<std::string> volumeExtensions() {
    return formatRegistry().extensions();
}

std::string volumeFormatsHelp() {
    return formatRegistry().help();
}

std::shared_ptr<Volume> readVolume(const std::string& path, const std::string& field,
                                   const std::string& who) {
    VolumeReadOptions options;
    options.field = field;
    return readVolume(path, options, who);
}

std::shared_ptr<Volume> readVolume(const std::string& path, const VolumeReadOptions& options,
                                   const std::string& who, SeriesInfo* series) {
    checkReadableFile(path, volumeExtensions(), who);
    const auto format = VolumeFormats::forExtension(lowerExtension(path));
    if (!format)  // checkReadableFile refuses unknown extensions; a format may not vanish
        throw Error(who + ": '" + path + "': no volume format reads it");
    return guardAllocations(path, who, [&] { return format->read(path, options, who, series); });
}

namespace {

std::shared_ptr<Volume> readPart(const std::string& path, const VolumeReadOptions& options,
                                 const std::string& who, const VoxelBox* box) {
    checkReadableFile(path, volumeExtensions(), who);
    const auto format = VolumeFormats::forExtension(lowerExtension(path));
    if (!format || !format->readPart)
        return nullptr;
    return guardAllocations(path, who, [&] { return format->readPart(path, options, who, box); });
}

}  // namespace

std::shared_ptr<Volume> readVolumeGrid(const std::string& path, const VolumeReadOptions& options,
                                       const std::string& who, bool& partial) {
    if (auto grid = readPart(path, options, who, nullptr)) {
        partial = true;
        return grid;
    }
    partial = false;
    return readVolume(path, options, who);
}

std::shared_ptr<Volume> readVolumePiece(const std::string& path, const VolumeReadOptions& options,
                                        const std::string& who, const VoxelBox& box,
                                        bool& partial) {
    if (auto piece = readPart(path, options, who, &box)) {
        partial = true;
        return piece;
    }
    partial = false;
    return readVolume(path, options, who)->cropped(box);
}

}  // namespace strata
