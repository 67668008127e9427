#pragma once

#include <memory>
#include <string>

#include "data/volume.h"

namespace strata {

// Reads an OpenDX regular grid, the form APBS, VMD and PyMOL write electrostatic potentials
// and densities in:
//
//   # comments
//   object 1 class gridpositions counts 57 52 26
//   origin -4.247 -6.575 -3.335
//   delta 0.257 0 0            <- world step of the first index (x)
//   delta 0 0.255 0            <- of the second (y)
//   delta 0 0 0.265            <- of the third (z); oblique deltas are kept as orientation
//   object 2 class gridconnections counts 57 52 26
//   object 3 class array type double rank 0 items 77064 data follows
//   v v v ...                  <- the LAST index varies fastest (z, then y, then x)
//   attribute "dep" string "positions"
//   object "potential" class field ...
//
// Text data only ('data follows', or just 'follows' as NGL writes it); rank 0 (scalars) or rank 1
// with shape 1 to 4 (vectors). Values become float32 (NaN and Inf are kept and counted). The fields
// are the array objects' names ("3" above); empty `field` takes the first. Errors give the line:
//   "VolumeSource: 'esp.dx': line 9: expected a number, got 'abc'"; a file with fewer values
// than announced is an error, never a partial volume.
std::shared_ptr<Volume> readOpenDx(const std::string& path, const std::string& field,
                                   const std::string& who = "VolumeSource");

}  // namespace strata
