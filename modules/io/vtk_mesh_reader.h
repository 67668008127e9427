#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/mesh.h"
#include "mesh_reader.h"
#include "vtk_series.h"

namespace strata {

// Reads a triangle mesh from VTK XML .vtp, legacy .vtk (polydata; unstructured, structured and
// rectilinear grids contribute their outer surface), .stl, .ply or .obj.
//
// Polygons and triangle strips are triangulated; lines and vertices are dropped. Normals: the
// file's point normals when it has them (normalised), else computed with vtkPolyDataNormals
// without splitting (the vertex count stays that of the file) and with consistent winding;
// they point to the side the file's polygon winding (counter-clockwise seen from outside, as
// STL, PLY and OBJ agree) makes the front. `scalarField` names a point-data array kept as
// Mesh::scalars (its magnitude when it has several components); empty keeps none. An 8-bit
// RGB or RGBA point array (the active scalars, else the first such array) becomes
// Mesh::colors, decoded from sRGB to linear with straight alpha.
//
// Every problem throws Error "<who>: '<path>': <what>": file not found, unsupported extension,
// truncated or corrupt file ("cannot read: ..."), "contains no triangles", unknown scalar
// field (lists the fields). Legacy .vtk files are walked before VTK reads them and .vtp headers
// checked (legacy_vtk_check.h, vtk_xml_check.h); PLY and OBJ files are read by Strata's own
// parsers (ply_reader.h, obj_reader.h). Counts the data cannot back, or that exceed the
// allocation limit (core/limits.h), fail before anything is allocated for them.
std::shared_ptr<Mesh> readVtkMesh(const std::string& path, const std::string& scalarField = "",
                                  const std::string& who = "MeshSource");

// The same for the VTK XML data sets of vtk_dataset_reader.h too (.vtu, .pvtu, .vtr, .vts,
// .pvti, .pvtp, .vtm, .pvd): their outer surface (vtkDataSetSurfaceFilter, per block for a
// multiblock). `time` picks the step of a .pvd series; `series` (optional) receives it.
std::shared_ptr<Mesh> readVtkMesh(const std::string& path, const std::string& scalarField,
                                  const std::string& who, const SeriesTime& time,
                                  SeriesInfo* series = nullptr);

// {".vtp", ".vtk", ".stl", ".ply", ".obj", and vtkXmlDatasetExtensions()}
std::vector<std::string> vtkMeshExtensions();

// The VTK family as mesh formats (mesh_reader.h's built-in ones), each read by readVtkMesh.
std::vector<MeshFormatInfo> vtkMeshFormats();

}  // namespace strata
