#pragma once

#include <cstdint>
#include <optional>

class vtkCellArray;
class vtkPolyData;

namespace strata {

// A cell's point id outside [0, pointCount). VTK's filters index the points with these ids
// unchecked, so a corrupt file must be refused before any of them runs.
struct BadPointId {
    std::int64_t cell;  // the cell's index in its cell array
    std::int64_t id;
    std::int64_t pointCount;
};

// The first such id in `cells` (none for a null array).
std::optional<BadPointId> findBadPointId(vtkCellArray* cells, std::int64_t pointCount);
// The first in a poly data's vertices, lines, polygons and strips, in that order.
std::optional<BadPointId> findBadPointId(vtkPolyData* poly);

}  // namespace strata
