#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/volume.h"
#include "vtk_series.h"

namespace strata {

// Reads one point-data array of a regular grid from VTK legacy .vtk (DATASET STRUCTURED_POINTS),
// VTK XML .vti or MetaImage .mha/.mhd into a Volume.
//
// `field` names the array; empty picks the active scalars, else the first array. Voxel types:
// float and uint8/uint16 are kept as they are; double and every other integer type become
// float32 (Volume has no signed or 32-bit integer formats; integers up to 2^24 stay exact).
// 1 to 4 components. Spacing, origin (the world position of the first voxel) and orientation
// come from the file: the direction matrix of .vti, MetaImage's TransformMatrix (read from the
// header by Strata, since VTK 9.1 drops it), identity for legacy files (their format has none).
// NaN and Inf voxels are kept, counted into Volume::nonFiniteCount and reported with one warning.
//
// Every problem throws Error "<who>: '<path>': <what>": file not found, unsupported extension,
// unknown field (lists the fields), unsupported type or component count, and files VTK cannot
// read completely ("cannot read: ..."); a truncated file never yields a Volume. Legacy files,
// .vti headers and MetaImage headers are checked before VTK reads them (legacy_vtk_check.h,
// vtk_xml_check.h, metaimage_header.h): sizes the file cannot back or that exceed the
// allocation limit (core/limits.h) fail first.
std::shared_ptr<Volume> readVtkVolume(const std::string& path, const std::string& field,
                                      const std::string& who = "VolumeSource");

// How to read a volume from a file that is not a regular grid, and which step of a series.
struct VolumeReadOptions {
    std::string field;
    // Samples along x, y and z of the grid that unstructured, rectilinear and structured data
    // (.vtu, .pvtu, .vtr, .vts, .vtm, .pvd of those) are resampled onto; image data ignores it.
    glm::ivec3 resolution{64, 64, 64};
    SeriesTime time;  // .pvd only
};

// As above, and the VTK XML datasets of vtk_dataset_reader.h: image data (.pvti, or a series
// of .vti) is read as it is; other data sets are resampled with vtkResampleToImage onto a
// regular grid over their bounds (the data's axes). Where the samples lie makes data that is
// already regular come out exact: a point-data array's grid runs from corner to corner of the
// bounds (resolution - 1 steps), a cell-data array's samples are the centres of resolution
// equal cells that tile the bounds. Both point and cell arrays can be read; `field` empty picks
// the active point scalars, else the first point array, else the first cell array. Samples
// outside every cell are NaN (empty to the renderer), never 0; the value type becomes float32.
// `series` (optional) receives the step a .pvd read.
std::shared_ptr<Volume> readVtkVolume(const std::string& path, const VolumeReadOptions& options,
                                      const std::string& who = "VolumeSource",
                                      SeriesInfo* series = nullptr);

// Part of a .vti, .pvti or MetaImage without reading the rest (VolumeFormatInfo::readPart):
// with `box` null the grid alone (no voxels; for .vti and .pvti VTK reads the headers and one
// voxel, for the type), else the voxels of *box as a piece of the grid (Volume::piece), equal
// to the whole volume read by readVtkVolume and cropped. MetaImage in part: uncompressed binary
// voxels in one data file, read row by row. Null where the whole file must be read (legacy
// .vtk, compressed or text MetaImage, the resampled grids, .vtm, .pvd).
std::shared_ptr<Volume> readVtkVolumePart(const std::string& path, const VolumeReadOptions& options,
                                          const std::string& who, const VoxelBox* box);

// {".vtk", ".vti", ".mha", ".mhd", and vtkXmlDatasetExtensions()}
std::vector<std::string> vtkVolumeExtensions();

}  // namespace strata
