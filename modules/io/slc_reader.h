#pragma once

#include <memory>
#include <string>

#include "data/volume.h"

namespace strata {

// Reads a VolVis SLC volume (VTK's vtkSLCReader's format; VTK's own reader checks nothing, so
// Strata parses it here, strictly):
//
//   11111                                   magic number
//   NX NY NZ BITS                           grid points, bits per voxel (8)
//   SX SY SZ                                spacing
//   UNIT ORIGIN MODIFICATION                 (ignored, as VTK does)
//   COMPRESSION                             0: raw slices, 1: run-length encoded slices
//   W H X<3 W H bytes>                      an icon (red, green, blue planes), skipped
//   per slice (z): NX NY bytes (raw), or    "SIZE X" and SIZE bytes of runs, each a count byte
//                                           c (c & 0x7f values; c & 0x80: that many literal
//                                           bytes follow, else one byte repeated) ended by a
//                                           count of 0
//
// The volume: 8-bit voxels at the origin with that spacing, field "SLCImage" (VTK's name). A
// slice that decodes to more or fewer than NX NY values, a run past its slice's bytes, a size
// past the file's end, or a claim larger than the data can hold (RLE yields at most 127 values
// per 2 bytes) is refused before anything larger than the file is allocated. Errors:
// "<who>: '<path>': <what>".
std::shared_ptr<Volume> readSlc(const std::string& path, const std::string& who = "VolumeSource");

}  // namespace strata
