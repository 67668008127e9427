#pragma once

#include <memory>
#include <string>

#include "data/volume.h"

namespace strata {

// Reads NRRD (http://teem.sourceforge.net/nrrd/format.html), attached (.nrrd: header, blank
// line, data) or detached (.nhdr with 'data file: name', relative to the header).
//
//   NRRD0004
//   type: float                      any of the NRRD scalar types; uint8, uint16 and float are
//   dimension: 3                     kept as they are, the others become float32
//   sizes: 64 64 32
//   space: left-posterior-superior   taken as it is (world = the NRRD space)
//   space directions: (0.9,0,0) (0,0.9,0) (0,0,1.5)
//   space origin: (-12,-30,4.5)      the centre of the first sample
//   endian: little
//   encoding: raw                    raw, text (ascii, txt) or gzip (gz; when built with zlib)
//
// Without 'space directions' the axes follow 'spacings' (1 where absent or nan) along x, y, z.
// Vector data has one non-spatial axis first (kinds 'vector', '3-vector', ...; direction
// 'none'), of 1 to 4 components. 2D images (dimension 2) become one-voxel-thick volumes.
// 'line skip' and 'byte skip' (also -1 for raw data: the data ends the file) are honoured;
// for gzip data the byte skip applies to the decompressed bytes. The volume has one field,
// "values"; `field` must be empty or that.
//
// Errors give the header line ("line 4: unknown type 'flaot'"); data shorter than the header
// announces is an error ("the raw data holds 1000 bytes, expected 4096"). Sizes are checked
// before anything is allocated for them (core/limits.h): multiplied without overflow, against
// the data (raw: the exact bytes; text: a byte per value; gzip: 1032 times its bytes) and the
// allocation limit. A data file must be a regular file ("the data file '/dev/zero' is not a
// regular file (a character device)").
std::shared_ptr<Volume> readNrrd(const std::string& path, const std::string& field,
                                 const std::string& who = "VolumeSource");

// Part of a NRRD file, for a data-parallel rank: box null reads the header alone and returns
// the grid without voxels; else the voxels of *box (inside the grid) as a piece (Volume::piece),
// read row by row so that nothing else of the data is read. Returns null where the data cannot
// be read in part (text or gzip encoding, a line skip) or where the whole reader must give the
// error (a truncated file, a data file it refuses); readNrrd then says what is wrong.
std::shared_ptr<Volume> readNrrdPart(const std::string& path, const std::string& field,
                                     const std::string& who, const VoxelBox* box);

// Whether gzip-encoded NRRD data can be read (Strata was built with zlib).
bool nrrdSupportsGzip();

}  // namespace strata
