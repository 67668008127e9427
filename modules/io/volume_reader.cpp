#include "volume_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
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
                SeriesInfo* series) { return readVtkVolume(path, options, who, series); }},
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
