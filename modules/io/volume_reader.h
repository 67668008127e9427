#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/error.h"
#include "data/volume.h"
#include "text_scanner.h"
#include "vtk_volume_reader.h"

namespace strata {

// Reads a volume from any format Strata knows, chosen by the file's extension:
//   .vtk .vti .mha .mhd  VTK legacy structured points, VTK XML image data, MetaImage
//                        (readVtkVolume)
//   .vtu .pvtu .vtr .vts VTK XML grids, resampled onto a regular grid, and .pvti, .vtm,
//   .pvti .vtm .pvd ...  .pvd series (readVtkVolume with VolumeReadOptions)
//   .dx                  OpenDX regular grids as APBS and VMD write them (readOpenDx)
//   .cube                Gaussian cube files (readCube)
//   .nrrd .nhdr          NRRD, attached or detached header (readNrrd)
//   .slc                 VolVis SLC, raw or run-length encoded (readSlc)
// `field` picks an array where the format holds several (empty: the first, or the active
// scalars). Errors: Error "<who>: '<path>': <what>", text formats with the line number.
std::shared_ptr<Volume> readVolume(const std::string& path, const std::string& field,
                                   const std::string& who = "VolumeSource");

// The same with the options of unstructured data and series (vtk_volume_reader.h: .vtu, .pvtu,
// .vtr, .vts, .vtm, .pvti, .pvd); `series` receives the step a .pvd read.
std::shared_ptr<Volume> readVolume(const std::string& path, const VolumeReadOptions& options,
                                   const std::string& who = "VolumeSource",
                                   SeriesInfo* series = nullptr);

// Every extension readVolume accepts, with its dot: those of every registered format.
std::vector<std::string> volumeExtensions();

// "VTK legacy structured points, ... (.vtk, .vti, ...); OpenDX ... (.dx)": every format and its
// extensions, for help texts.
std::string volumeFormatsHelp();

// A volume file format readVolume reads, chosen by the file's extension: its name, its
// extensions (lower case, with the dot), a line on what it reads, and the reader. The reader
// throws Error "<who>: '<path>': <what>" (VolumeFileContext helps) and must be strict with
// hostile input (docs/reliability.md); readVolume has checked that the file is a readable
// regular file, and counts its allocations against the limit (core/limits.h).
struct VolumeFormatInfo {
    std::string name;
    std::vector<std::string> extensions;
    std::string help;
    std::function<std::shared_ptr<Volume>(const std::string& path, const VolumeReadOptions& options,
                                          const std::string& who, SeriesInfo* series)>
        read;
    // Optional: part of a file without reading the rest (a data-parallel rank's piece). With
    // box null the grid from the header alone (no voxels), else the voxels of *box as a piece
    // (Volume::piece). Null where this file cannot be read in part; readVolumeGrid and
    // readVolumePiece then read it whole.
    std::function<std::shared_ptr<Volume>(const std::string& path, const VolumeReadOptions& options,
                                          const std::string& who, const VoxelBox* box)>
        readPart;
};

// The grid of a volume file without its voxels, from the header where the format can
// (partial: true); else the whole volume is read (partial: false) and returned with its voxels.
std::shared_ptr<Volume> readVolumeGrid(const std::string& path, const VolumeReadOptions& options,
                                       const std::string& who, bool& partial);

// The voxels `box` of a volume file as a piece (Volume::piece): read alone where the format
// can (partial: true), else the whole file is read and cropped (partial: false).
std::shared_ptr<Volume> readVolumePiece(const std::string& path, const VolumeReadOptions& options,
                                        const std::string& who, const VoxelBox& box, bool& partial);

// The registry of volume formats, as ABufferLayouts is for layouts: the built-in ones (VTK
// legacy and XML with MetaImage, OpenDX, Gaussian cube, NRRD), and any a plugin module adds
// from its registration function (once per process: the module loader runs it once). The
// extension list of VolumeSource's file property comes from it.
class VolumeFormats {
public:
    // Throws Error when the name or an extension is taken, or the format has no reader.
    static void add(VolumeFormatInfo info);
    static std::vector<VolumeFormatInfo> all();
    // The format of an extension (with its dot, any case); null when none reads it.
    static std::optional<VolumeFormatInfo> forExtension(const std::string& extension);
};

// Shared by the text-format readers (OpenDX, cube, NRRD) so that they fail alike.
struct VolumeFileContext {
    const std::string& path;
    const std::string& who;

    // "<who>: '<path>': <what>"
    Error fail(const std::string& what) const;
    // "<who>: '<path>': line <line>: <what>"
    Error failAt(std::size_t line, const std::string& what) const;
    // The whole file; throws "<who>: '<path>': cannot open the file".
    std::string readText() const;
};

// Sets spacing and orientation from the three grid axes (world step per index, as columns).
// Throws "<who>: '<path>': line <line>: ..." for a zero-length axis or axes that span no volume.
void setVolumeAxes(Volume& volume, const glm::dmat3& axes, const VolumeFileContext& context,
                   std::size_t line);

// Checks the volume, computes the statistics and warns once when voxels are NaN or Inf
// (they are kept and rendered as empty).
void finishVolume(Volume& volume, const VolumeFileContext& context);

// The scalar types raw voxel data is stored in (NRRD's and MetaImage's element types).
enum class RawScalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float, Double };
std::size_t rawScalarBytes(RawScalar type);
// How a Volume keeps it: uint8, uint16 and float as they are, every other type as float32.
VoxelFormat rawScalarVoxelFormat(RawScalar type);
// One stored value as a double (`swap`: stored in the other byte order).
double loadRawScalar(const std::uint8_t* p, RawScalar type, bool swap);

// The voxels `box` of `grid` from uncompressed raw data that starts at byte `start` of
// `dataPath` (x fastest, components innermost), read row by row with seeks so that nothing
// else of the file is read: a piece of the grid (Volume::pieceGrid) in
// rawScalarVoxelFormat(type), its statistics computed (finishVolume, whose warnings name
// `context`'s file). Throws "<who>: '<dataPath>': cannot read N bytes at offset M" when the data
// file is shorter.
std::shared_ptr<Volume> readRawPiece(const Volume& grid, const std::string& dataPath,
                                     std::uint64_t start, RawScalar type, bool swap,
                                     const VoxelBox& box, const VolumeFileContext& context);

// Reads `count` numbers as float32 into `out` (null: checks them without storing them). Throws
//   "<who>: '<path>': line 9: expected a number, got 'abc'" or
//   "<who>: '<path>': line 30: the file ends after 70 of 77 values".
void readTextValues(TextScanner& scanner, std::size_t count, float* out,
                    const VolumeFileContext& context);

// Text values take at least one character each: when a header claims more values than the
// rest of the text has bytes, walks them without storing (which throws readTextValues' "line
// N: the file ends after k of <claim> values"), so that nothing is allocated for the claim.
void checkTextClaim(TextScanner scanner, std::uint64_t values, std::size_t bytesLeft,
                    const VolumeFileContext& context);

// Picks `field` among `fields` (empty picks the first); throws
// "<who>: '<path>': field 'x' not found (fields: a, b)".
std::size_t selectField(const std::vector<std::string>& fields, const std::string& field,
                        const VolumeFileContext& context);

}  // namespace strata
