#pragma once

#include <optional>
#include <string>
#include <vector>

namespace strata {

// Reads the XML header of a VTK XML file (.vti, .vtp, .vtu, .vtr, .vts) up to its appended
// data, without decoding any array, and throws Error("<what>") when an array it declares cannot
// be allocated (core/limits.h) or cannot be in the file: more bytes than the file holds (raw or
// base64 data), than 1032 times the file (zlib or LZ4 compressed: deflate's largest ratio), or
// more ASCII values than the file has bytes. Sizes come from WholeExtent and the pieces'
// Extent (.vti, .vtr, .vts) or NumberOfPoints, NumberOfCells (.vtu), NumberOfVerts,
// NumberOfLines, NumberOfStrips and NumberOfPolys (.vtp), with each DataArray's type and
// NumberOfComponents:
//   "PointData array 'scalars': header claims 100000 x 100000 x 100000 points x 4 bytes =
//    4e15 bytes, the file holds only 1234 bytes"
// Then it reads the header in front of each binary array (inline base64 or appended, raw or
// base64), in the file's header_type and byte order: the byte count of uncompressed data must
// fit in the file; of compressed data, the block table must fit in the file, the compressed
// blocks must add up to no more than the file holds, a block must pass the allocation limit,
// and a zlib or LZ4 block cannot inflate more than 1032 times:
//   "PointData array 'density': its compression header claims 103079215105 blocks, the file
//    holds only 54 bytes after it"
// VTK allocates what these headers claim before it reads the data, so a hostile header would
// otherwise end in std::bad_alloc or an allocation that takes the machine's memory. A header it
// cannot make sense of is left to VTK.
void checkVtkXmlFile(const std::string& path);

// A file a VTK XML file names: a piece of a parallel file (<Piece Source="...">), a block of a
// multiblock file or a step of a collection (<DataSet file="..." timestep="...">), as written
// (relative to the naming file's folder).
struct VtkXmlReference {
    std::string file;
    std::optional<double> time;  // a collection's timestep
};

// The <VTKFile type="..."> of a VTK XML file and the files it names, read from its header with
// the same tag reader as checkVtkXmlFile. Throws Error("<what>") for a file that is not VTK XML
// or a timestep that is not a number.
struct VtkXmlReferences {
    std::string type;  // "PUnstructuredGrid", "vtkMultiBlockDataSet", "Collection", ...
    std::vector<VtkXmlReference> files;
    // The names of the point and cell arrays it declares (<PPointData>/<PCellData> of a
    // parallel file) or holds (<PointData>/<CellData> of its pieces), each name once.
    std::vector<std::string> pointArrays;
    std::vector<std::string> cellArrays;
};
VtkXmlReferences readVtkXmlReferences(const std::string& path);

}  // namespace strata
