#pragma once

#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkSmartPointer.h>

#include <array>
#include <string>
#include <vector>

#include "data/volume.h"
#include "reader_support.h"
#include "vtk_series.h"

namespace strata {

class VtkMessageCapture;

// The VTK XML datasets read through VTK's own readers, shared by the mesh and volume readers
// (including this header needs VTK's; strata_io links VTK privately):
//   .vtu .vtr .vts         unstructured, rectilinear and structured grids
//   .pvtu .pvti .pvtp      parallel files and their pieces (also .pvtr, .pvts)
//   .vtm                   multiblock files and the files of their blocks
//   .pvd                   ParaView time series; `time` picks the step (vtk_series.h)
// Before VTK sees a file, its header is read (vtk_xml_check.h): its <VTKFile type> must be the
// one its extension says, every piece, block and step it names must exist, be a regular file
// of the right type and pass checkVtkXmlFile, and every array a parallel file declares must be
// in every piece. Errors: FileSource's "<who>: '<path>': cannot read: piece 4 of 4
// 'T0000000500/003.vtu': file not found", VTK's own complaints collected by `capture`.
std::vector<std::string> vtkXmlDatasetExtensions();

struct VtkDataset {
    vtkSmartPointer<vtkDataObject> data;  // a vtkDataSet, or a vtkMultiBlockDataSet for .vtm
    SeriesInfo series;
};

VtkDataset readVtkXmlDataset(const FileSource& source, const SeriesTime& time,
                             VtkMessageCapture& capture);

// Part of the image data of a .vti or .pvti (checked as readVtkXmlDataset checks it): the
// voxels `box` (indices from the whole extent's first voxel, inside it) are read and returned
// as VTK's image of that sub-extent, and `whole` is set to the file's whole extent (VTK's:
// first and last index per axis). VTK's XML readers read only the rows an extent needs (raw,
// base64 or compressed blocks alike) and only the pieces of a .pvti that overlap it.
vtkSmartPointer<vtkImageData> readVtkXmlImageExtent(const FileSource& source,
                                                    VtkMessageCapture& capture,
                                                    std::array<int, 6>& whole, const VoxelBox& box);

// "point data: a, b; cell data: c" for messages; the blocks of a multiblock are visited.
std::string describeDatasetArrays(vtkDataObject* data);

}  // namespace strata
