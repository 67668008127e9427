#include "volume.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "core/error.h"

namespace strata {

std::string_view voxelFormatName(VoxelFormat format) {
    switch (format) {
        case VoxelFormat::Float32:
            return "float32";
        case VoxelFormat::UInt8:
            return "uint8";
        case VoxelFormat::UInt16:
            return "uint16";
    }
    return "?";
}

std::size_t voxelFormatBytes(VoxelFormat format) {
    switch (format) {
        case VoxelFormat::Float32:
            return 4;
        case VoxelFormat::UInt8:
            return 1;
        case VoxelFormat::UInt16:
            return 2;
    }
    return 0;
}

double Volume::value(int i, int j, int k, int c) const {
    const std::size_t index =
        ((static_cast<std::size_t>(k) * dimensions.y + j) * dimensions.x + i) * components + c;
    switch (format) {
        case VoxelFormat::Float32: {
            float v;
            std::memcpy(&v, bytes.data() + index * 4, 4);
            return v;
        }
        case VoxelFormat::UInt8:
            return bytes[index];
        case VoxelFormat::UInt16: {
            std::uint16_t v;
            std::memcpy(&v, bytes.data() + index * 2, 2);
            return v;
        }
    }
    return 0;
}

glm::dmat4 Volume::indexToWorld() const {
    glm::dmat4 m(1.0);
    for (int c = 0; c < 3; ++c) {
        m[c] = glm::dvec4(orientation[c] * spacing[c], 0.0);
    }
    m[3] = glm::dvec4(origin, 1.0);
    return m;
}

Bounds Volume::worldBounds() const {
    Bounds b;
    const glm::dmat4 m = indexToWorld();
    const glm::dvec3 last = glm::dvec3(glm::max(dimensions - 1, glm::ivec3(0)));
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 index((corner & 1) ? last.x : 0, (corner & 2) ? last.y : 0,
                               (corner & 4) ? last.z : 0);
        b.extend(glm::dvec3(m * glm::dvec4(index, 1.0)));
    }
    return b;
}

Bounds Volume::wholeWorldBounds() const {
    if (!piece)
        return worldBounds();
    Volume whole;
    whole.dimensions = piece->wholeDimensions;
    whole.spacing = spacing;
    whole.orientation = orientation;
    whole.origin = piece->wholeOrigin;
    return whole.worldBounds();
}

VoxelBox Volume::voxelsCovering(const Bounds& box, int ghost) const {
    const glm::ivec3 d = dimensions;
    VoxelBox out{glm::ivec3(0), d - 1};
    if (box.empty())
        return out;
    // The box's corners in index space; their bounds hold every index point inside the box.
    const glm::dmat4 worldToIndex = glm::inverse(indexToWorld());
    glm::dvec3 a(std::numeric_limits<double>::infinity()), b(-a);
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 corner((c & 1) ? box.max.x : box.min.x, (c & 2) ? box.max.y : box.min.y,
                                (c & 4) ? box.max.z : box.min.z);
        const glm::dvec3 index = glm::dvec3(worldToIndex * glm::dvec4(corner, 1.0));
        a = glm::min(a, index);
        b = glm::max(b, index);
    }
    for (int k = 0; k < 3; ++k) {
        const double boxLo = d[k] == 1 ? -0.5 : 0.0;
        const double boxHi = d[k] == 1 ? 0.5 : double(d[k] - 1);
        if (!(b[k] >= boxLo && a[k] <= boxHi))
            return VoxelBox{glm::ivec3(1), glm::ivec3(0)};  // the box does not reach the grid
        out.lo[k] = static_cast<int>(std::max(0.0, std::floor(a[k]) - ghost));
        out.hi[k] = static_cast<int>(std::min(double(d[k] - 1), std::ceil(b[k]) + ghost));
    }
    return out;
}

Volume Volume::pieceGrid(const VoxelBox& box) const {
    if (box.empty() || glm::any(glm::lessThan(box.lo, glm::ivec3(0))) ||
        glm::any(glm::greaterThanEqual(box.hi, dimensions)))
        throw Error("Volume: voxels [" + std::to_string(box.lo.x) + ", " +
                    std::to_string(box.lo.y) + ", " + std::to_string(box.lo.z) + "] to [" +
                    std::to_string(box.hi.x) + ", " + std::to_string(box.hi.y) + ", " +
                    std::to_string(box.hi.z) + "] are not a piece of a grid of " +
                    std::to_string(dimensions.x) + "x" + std::to_string(dimensions.y) + "x" +
                    std::to_string(dimensions.z));
    Volume p;
    p.dimensions = box.size();
    p.components = components;
    p.format = format;
    p.spacing = spacing;
    p.orientation = orientation;
    p.origin = origin + orientation * (glm::dvec3(box.lo) * spacing);
    p.fieldName = fieldName;
    p.style = style;
    const VolumePiece whole = piece.value_or(VolumePiece{dimensions, glm::ivec3(0), origin});
    p.piece = VolumePiece{whole.wholeDimensions, whole.offset + box.lo, whole.wholeOrigin};
    return p;
}

std::shared_ptr<Volume> Volume::cropped(const VoxelBox& box) const {
    auto p = std::make_shared<Volume>(pieceGrid(box));
    validate("Volume");
    const std::size_t voxel = std::size_t(components) * voxelFormatBytes(format);
    const glm::ivec3 n = p->dimensions;
    p->bytes.resize(p->voxelCount() * voxel);
    const std::size_t row = std::size_t(n.x) * voxel;
    for (int z = 0; z < n.z; ++z) {
        for (int y = 0; y < n.y; ++y) {
            const std::size_t from = ((std::size_t(box.lo.z + z) * std::size_t(dimensions.y) +
                                       std::size_t(box.lo.y + y)) *
                                          std::size_t(dimensions.x) +
                                      std::size_t(box.lo.x)) *
                                     voxel;
            std::memcpy(
                p->bytes.data() + (std::size_t(z) * std::size_t(n.y) + std::size_t(y)) * row,
                bytes.data() + from, row);
        }
    }
    p->updateStatistics();
    return p;
}

std::optional<std::uint64_t> Volume::expectedBytes() const {
    if (dimensions.x < 1 || dimensions.y < 1 || dimensions.z < 1 || components < 1) {
        return std::nullopt;
    }
    std::uint64_t total = voxelFormatBytes(format);
    for (const std::uint64_t factor : {std::uint64_t(dimensions.x), std::uint64_t(dimensions.y),
                                       std::uint64_t(dimensions.z), std::uint64_t(components)}) {
        if (__builtin_mul_overflow(total, factor, &total)) {
            return std::nullopt;
        }
    }
    return total;
}

void Volume::updateStatistics() {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -std::numeric_limits<double>::infinity();
    nonFiniteCount = 0;
    valueRange = glm::dvec2(0.0);
    const auto expected = expectedBytes();
    if (!expected || *expected == 0 || bytes.size() != *expected) {
        return;
    }
    const std::size_t n = voxelCount();
    const std::size_t bytesPerValue = voxelFormatBytes(format);
    for (std::size_t v = 0; v < n; ++v) {
        double sumSquares = 0;
        bool finite = true;
        double scalar = 0;
        for (int c = 0; c < components; ++c) {
            const std::size_t index = v * components + c;
            double x = 0;
            if (format == VoxelFormat::Float32) {
                float f;
                std::memcpy(&f, bytes.data() + index * bytesPerValue, 4);
                x = f;
            } else if (format == VoxelFormat::UInt8) {
                x = bytes[index];
            } else {
                std::uint16_t u;
                std::memcpy(&u, bytes.data() + index * bytesPerValue, 2);
                x = u;
            }
            finite = finite && std::isfinite(x);
            sumSquares += x * x;
            scalar = x;
        }
        if (!finite) {
            ++nonFiniteCount;
            continue;
        }
        const double value = components == 1 ? scalar : std::sqrt(sumSquares);
        lo = std::min(lo, value);
        hi = std::max(hi, value);
    }
    valueRange = lo <= hi ? glm::dvec2(lo, hi) : glm::dvec2(0.0);
}

void Volume::validate(const std::string& who) const {
    if (dimensions.x < 1 || dimensions.y < 1 || dimensions.z < 1) {
        throw Error(who + ": invalid volume dimensions " + std::to_string(dimensions.x) + "x" +
                    std::to_string(dimensions.y) + "x" + std::to_string(dimensions.z));
    }
    if (components < 1 || components > 4) {
        throw Error(who + ": invalid volume: " + std::to_string(components) +
                    " components (1 to 4 allowed)");
    }
    const auto expected = expectedBytes();
    if (!expected) {
        throw Error(who + ": invalid volume: " + std::to_string(dimensions.x) + "x" +
                    std::to_string(dimensions.y) + "x" + std::to_string(dimensions.z) + " x " +
                    std::to_string(components) + " components is more than 2^64 bytes");
    }
    if (bytes.size() != *expected) {
        throw Error(who + ": invalid volume: " + std::to_string(bytes.size()) +
                    " bytes, expected " + std::to_string(*expected));
    }
}

}  // namespace strata
