#pragma once

#include <string>

namespace strata {

// Walks a PLY file (ASCII or binary, either byte order) element by element without building
// anything, and throws Error("<what>") if the header is malformed, the data ends before the
// header's element counts are reached, or a face refers to a vertex that does not exist.
// VTK 9.1's vtkPLYReader corrupts its heap on such files (a PLY cut in half aborts the process
// with "double free"), so the mesh reader runs this before handing the file to VTK.
void checkPlyFile(const std::string& path);

}  // namespace strata
