#pragma once

#include <memory>
#include <string>

#include "data/volume.h"

namespace strata {

// Reads a Gaussian cube file (densities, potentials, molecular orbitals):
//
//   line 1, 2   comments
//   line 3      atoms  origin x y z  [values per point]
//   line 4-6    n_i  axis_i x y z    grid points and world step of axis i (x, y, z)
//   |atoms| lines  Z  charge  x y z
//   [atoms < 0: the orbital count and numbers, e.g. "1 21"]
//   values      axis 1 outermost, axis 3 fastest; orbitals innermost
//
// Units: a positive point count means bohr, a negative one angstrom (Gaussian's convention,
// per axis; the origin follows axis 1). Strata converts bohr to angstrom
// (1 bohr = 0.529177210903 A) so that cube grids line up with PDB, PQR and OpenDX data, which
// are in angstrom. Oblique axes are kept as the volume's orientation.
//
// Fields: "values", or "mo<n>" for each orbital of an orbital cube (n as in the file);
// empty `field` takes the first. Atoms are skipped. Errors give the line:
//   "VolumeSource: 'x.cube': line 4: expected 'n x y z' (grid points and axis step)".
std::shared_ptr<Volume> readCube(const std::string& path, const std::string& field,
                                 const std::string& who = "VolumeSource");

inline constexpr double kBohrInAngstrom = 0.529177210903;

}  // namespace strata
