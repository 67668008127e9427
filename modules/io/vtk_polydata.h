#pragma once

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "data/mesh.h"

namespace strata {

// The mesh as VTK polydata: float points, "Normals", triangles, the scalar as the point array
// "scalars" and vertex colours as display-encoded RGBA point scalars. What writeVtkMesh writes;
// strata_bench_peer hands meshes to VTK's renderer with it. Including it needs VTK's headers
// (strata_io links VTK privately).
vtkSmartPointer<vtkPolyData> toVtkPolyData(const Mesh& mesh);

}  // namespace strata
