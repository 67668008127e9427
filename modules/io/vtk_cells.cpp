#include "vtk_cells.h"

#include <vtkCellArray.h>
#include <vtkCellArrayIterator.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

namespace strata {

std::optional<BadPointId> findBadPointId(vtkCellArray* cells, std::int64_t pointCount) {
    if (!cells)
        return std::nullopt;
    auto it = vtk::TakeSmartPointer(cells->NewIterator());
    for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell()) {
        vtkIdType n = 0;
        const vtkIdType* ids = nullptr;
        it->GetCurrentCell(n, ids);
        for (vtkIdType k = 0; k < n; ++k) {
            if (ids[k] < 0 || ids[k] >= pointCount)
                return BadPointId{it->GetCurrentCellId(), ids[k], pointCount};
        }
    }
    return std::nullopt;
}

std::optional<BadPointId> findBadPointId(vtkPolyData* poly) {
    for (vtkCellArray* cells :
         {poly->GetVerts(), poly->GetLines(), poly->GetPolys(), poly->GetStrips()}) {
        if (auto bad = findBadPointId(cells, poly->GetNumberOfPoints()))
            return bad;
    }
    return std::nullopt;
}

}  // namespace strata
