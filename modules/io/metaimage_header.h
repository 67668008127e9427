#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

namespace strata {

// The parts of a MetaImage (.mha/.mhd) header that VTK 9.1's vtkMetaImageReader either drops
// (TransformMatrix: it always returns an identity direction) or does not check (a data file
// that is missing or too short: metaio prints to std::cerr and VTK returns garbage voxels
// without reporting an error). Parsing them first lets the volume reader fail with a clear
// message before VTK gets to see a broken file.
struct MetaImageHeader {
    int dimensionCount = 0;
    std::vector<long long> dimensions;
    int channels = 1;
    std::string elementType;  // "MET_FLOAT", ...
    std::string dataFile;     // "LOCAL", a file name relative to the header, "LIST" or a pattern
    bool binary = true;
    bool compressed = false;
    std::optional<long long> compressedSize;
    long long headerSize = 0;  // bytes to skip in the data file; -1: the data ends the file
    // Axis directions (columns), from TransformMatrix (or its synonyms Rotation, Orientation).
    std::optional<glm::dmat3> orientation;
    // For LOCAL data: where the voxels start in the .mha file.
    std::uint64_t localDataOffset = 0;
    bool bigEndian = false;  // BinaryDataByteOrderMSB (or ElementByteOrderMSB)

    // Found by checkMetaImageData: the data file and where its voxels start.
    std::string dataPath;
    std::uint64_t dataOffset = 0;
    // Set when CompressedDataSize understates the zlib stream, which goes on to its end in the
    // rest of the data file (VTK's frog example, frogtissue.mhd, claims 260020 of 262087 bytes):
    // the stream's length. metaio would inflate only the claimed bytes and leave the last voxels
    // unset, so the volume reader inflates the stream itself.
    std::optional<long long> compressedSizeFound;
};

// Reads and checks the header. Throws Error("<what>") without a prefix; the caller adds who
// and the file name.
MetaImageHeader parseMetaImageHeader(const std::string& path);

// Checks that the voxel data the header announces is all there and can be allocated (core/
// limits.h), and that the data file is a regular file; LIST and file-name patterns (data over
// several files) are refused. Throws Error("<what>"). Fills in the header's dataPath,
// dataOffset and compressedSizeFound.
void checkMetaImageData(const std::string& path, MetaImageHeader& header);

// The voxel bytes of a compressed MetaImage whose CompressedDataSize understates its stream
// (header.compressedSizeFound), inflated from the whole stream and in the host's byte order.
// Throws Error("<what>").
std::vector<std::uint8_t> inflateMetaImageData(const MetaImageHeader& header, std::uint64_t bytes);

}  // namespace strata
