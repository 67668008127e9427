#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mesh.h"
#include "volume_style.h"

namespace strata {

enum class VoxelFormat { Float32, UInt8, UInt16 };

std::string_view voxelFormatName(VoxelFormat format);
std::size_t voxelFormatBytes(VoxelFormat format);

// A regular grid of scalar or vector samples with its place in the world:
//   world = origin + orientation * (index * spacing)
// Values are stored interleaved (x fastest, then y, then z; components innermost).
struct Volume {
    static constexpr std::string_view kDataTypeName = "Volume";

    glm::ivec3 dimensions{0};
    int components = 1;
    VoxelFormat format = VoxelFormat::Float32;
    glm::dvec3 spacing{1.0};
    glm::dvec3 origin{0.0};
    glm::dmat3 orientation{1.0};
    std::vector<std::uint8_t> bytes;  // dimensions.x*y*z * components * voxelFormatBytes(format)
    std::string fieldName;            // the array it was read from

    // Range of finite values over all components (vector volumes: of the magnitude instead).
    glm::dvec2 valueRange{0.0, 0.0};
    // Voxels holding NaN or Inf in any component; the renderer treats them as empty.
    std::size_t nonFiniteCount = 0;
    // How the ray caster shows it (set by VolumeAppearance); null: the renderer's defaults.
    std::shared_ptr<const VolumeStyle> style;

    std::size_t voxelCount() const {
        return static_cast<std::size_t>(dimensions.x) * static_cast<std::size_t>(dimensions.y) *
               static_cast<std::size_t>(dimensions.z);
    }
    // Component `c` of voxel (i, j, k) as a double.
    double value(int i, int j, int k, int c = 0) const;
    // index -> world, as a 4x4 affine matrix.
    glm::dmat4 indexToWorld() const;
    // The world-space box of the grid's sample positions (corners at index 0 and dims-1).
    Bounds worldBounds() const;

    // The bytes the dimensions, components and format call for; nullopt when a dimension or the
    // component count is below 1 or the product does not fit in 64 bits.
    std::optional<std::uint64_t> expectedBytes() const;
    // Recomputes valueRange and nonFiniteCount from the data. A volume whose bytes do not match
    // expectedBytes() (no data yet, or a reader's bug) gets empty statistics without a byte
    // being read; validate() says what is wrong with it.
    void updateStatistics();
    // Throws Error (prefixed with `who`) if the byte count does not match the dimensions.
    void validate(const std::string& who) const;
};

}  // namespace strata
