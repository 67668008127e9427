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

// A box of voxel indices, `lo` to `hi` inclusive on each axis; empty when hi < lo on some axis.
struct VoxelBox {
    glm::ivec3 lo{0}, hi{-1};
    bool empty() const { return glm::any(glm::lessThan(hi, lo)); }
    glm::ivec3 size() const { return glm::max(hi - lo + 1, glm::ivec3(0)); }
};

// Where a volume that holds part of a larger grid lies in it (a data-parallel rank's piece,
// `strata run --distribute data`): its voxel (0, 0, 0) is voxel `offset` of the whole grid of
// `wholeDimensions` samples. The piece's own origin already includes the offset, so nothing
// that places its voxels in the world needs this; what depends on the whole grid does (the
// camera's fit, IsoSurface's vertices, which it places from the whole grid's origin so that
// every rank's copy of a triangle is the same).
struct VolumePiece {
    glm::ivec3 wholeDimensions{0};
    glm::ivec3 offset{0};
    glm::dvec3 wholeOrigin{0.0};  // the whole grid's origin as read (not recomputed)
};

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
    // dimensions.x*y*z * components * voxelFormatBytes(format); shared with copies until changed
    // (SharedVector), so a styled copy holds no second set of voxels.
    SharedVector<std::uint8_t> bytes;
    std::string fieldName;  // the array it was read from

    // Range of finite values over all components (vector volumes: of the magnitude instead).
    glm::dvec2 valueRange{0.0, 0.0};
    // Voxels holding NaN or Inf in any component; the renderer treats them as empty.
    std::size_t nonFiniteCount = 0;
    // How the ray caster shows it (set by VolumeAppearance); null: the renderer's defaults.
    std::shared_ptr<const VolumeStyle> style;
    // Set when the volume is part of a larger grid (valueRange and nonFiniteCount are then the
    // piece's own).
    std::optional<VolumePiece> piece;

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
    // The same for the whole grid a piece belongs to (worldBounds() when it is not a piece).
    Bounds wholeWorldBounds() const;
    // The voxels whose samples a box in world units needs: every index point inside the box,
    // with `ghost` voxels to spare on each side, clamped to the grid (empty when the box misses
    // the grid's sample box; an axis of one sample counts as [-0.5, 0.5]). Uses only the
    // geometry, so it works on a grid read without its voxels.
    VoxelBox voxelsCovering(const Bounds& box, int ghost) const;
    // The geometry of the voxels `box` (inside the grid) as a piece of this grid's whole grid:
    // dimensions, origin moved to voxel box.lo, the format and components; no voxels.
    Volume pieceGrid(const VoxelBox& box) const;
    // pieceGrid with the voxels copied and the statistics of the piece.
    std::shared_ptr<Volume> cropped(const VoxelBox& box) const;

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
