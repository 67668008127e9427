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
