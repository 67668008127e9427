#pragma once

#include <string>

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

namespace strata {

// Reads a PLY file (ASCII or binary, either byte order) into polydata:
// - the 'vertex' element's x, y, z as the points; nx, ny, nz as "Normals"; red, green, blue
//   (and alpha) as 8-bit colours "RGB" ("RGBA"), integers as written, floats taken as 0..1;
//   every other scalar vertex property as a float point array of its own name (for a scalar
//   field such as "quality" or "intensity");
// - the 'face' element's vertex_indices (or vertex_index) lists as polygons.
// Other elements and list properties are read past. Throws Error("<what>") without the file
// name when the header is malformed, the data end before the header's element counts are
// reached, a value is not a number, a position is not finite or a face refers to a vertex that
// does not exist.
//
// Strata parses PLY itself: VTK 9.1's vtkPLYReader corrupts its heap, reads out of bounds or
// crashes on cut, malformed and hostile files (fuzz/regressions/ply), and a check in front of it
// could not cover everything it assumes.
vtkSmartPointer<vtkPolyData> readPlyFile(const std::string& path);

}  // namespace strata
