#pragma once

#include <cstdint>
#include <string>

namespace strata {

// What checkLegacyVtkFile learnt about a legacy .vtk file.
struct LegacyVtkSummary {
    std::string dataset;  // "POLYDATA", "STRUCTURED_POINTS", "UNSTRUCTURED_GRID", ...
    std::uint64_t points = 0;
    std::uint64_t cells = 0;
};

// Walks a legacy VTK file (ASCII or BINARY, cells in the 4.x layout or as 5.x offsets and
// connectivity) section by section without building anything, and throws Error("<what>")
// when:
//  - the header is malformed or the dataset type is not one of the five VTK data sets;
//  - a section claims more than the allocation limit (core/limits.h), or more values than the
//    rest of the file can hold (binary: the exact bytes; ASCII: at least one byte each);
//  - the data ends before a section's counts are reached;
//  - cells are inconsistent: a cell running past its section, offsets out of order, a point id
//    out of range, a cell type with the wrong number of points, CELL_TYPES, POINT_DATA or
//    CELL_DATA counts that do not match the geometry.
// VTK 9.1's legacy reader ignores a short read inside a data array and builds cells from
// uninitialised offsets (a polydata file cut inside POLYGONS crashes it), so the readers run
// this before handing a file to VTK.
LegacyVtkSummary checkLegacyVtkFile(const std::string& path);

}  // namespace strata
