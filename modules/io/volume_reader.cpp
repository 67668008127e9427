#include "volume_reader.h"

#include <algorithm>
#include <cmath>

#include "core/logging.h"
#include "core/strings.h"
#include "cube_reader.h"
#include "nrrd_reader.h"
#include "opendx_reader.h"
#include "reader_support.h"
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

std::vector<std::string> volumeExtensions() {
    std::vector<std::string> all = vtkVolumeExtensions();
    for (const char* ext : {".dx", ".cube", ".nrrd", ".nhdr"})
        all.emplace_back(ext);
    return all;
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
    const std::string ext = lowerExtension(path);
    return guardAllocations(path, who, [&] {
        if (ext == ".dx")
            return readOpenDx(path, options.field, who);
        if (ext == ".cube")
            return readCube(path, options.field, who);
        if (ext == ".nrrd" || ext == ".nhdr")
            return readNrrd(path, options.field, who);
        return readVtkVolume(path, options, who, series);
    });
}

}  // namespace strata
