#pragma once

#include <string>
#include <vector>

#include "data/volume.h"

namespace strata {

// Writes a volume so that ParaView, APBS's tools or any NRRD reader can check it, and so that
// VolumeSource reads back exactly the same samples, origin, spacing and orientation:
//   .vti   VTK XML image data (binary, zlib), the voxel format kept, orientation as Direction
//   .dx    OpenDX text grid as APBS writes it (origin, three deltas = orientation * spacing,
//          values with 9 significant digits, z fastest); scalars and vectors, read back as
//          float32 (exact for float32, uint8 and uint16 values)
//   .nrrd  NRRD 0005, raw little-endian data, the voxel format kept, space directions and
//          space origin
// Encoded in memory and written by writeOutputFile (whole or not at all). Errors: "<who>:
// cannot write 'x.vti': ...".
void writeVolume(const Volume& volume, const std::string& path,
                 const std::string& who = "VolumeWriter");
std::vector<std::string> volumeWriterExtensions();

}  // namespace strata
