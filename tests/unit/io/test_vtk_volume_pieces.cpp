// Pieces of VTK XML image data for data-parallel ranks (readVtkVolumePart, issue 26): the grid
// from the headers without the voxels, and a box's voxels read alone (VTK's XML readers read only
// the rows of an extent, and only the pieces of a .pvti that overlap it) equal to the whole
// volume read and cropped, bit for bit, for every encoding the writer has, kept and converted
// types, vector data, an extent that does not start at 0 and a .pvti of two pieces. Formats VTK
// reads whole are left to the whole reader (null).

#include <gtest/gtest.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMetaImageWriter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkShortArray.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLImageDataWriter.h>

#include <fstream>
#include <string>

#include "io/volume_reader.h"
#include "io/vtk_volume_reader.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::TempDir;

constexpr int kNx = 7, kNy = 5, kNz = 6;

// An image of the extent [x0, x0 + nx - 1] x ... whose values depend on the global index, so
// that pieces of it cut from anywhere hold the whole grid's values.
template <class Array>
vtkSmartPointer<vtkImageData> makeImage(glm::ivec3 lo, glm::ivec3 hi, int components) {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetExtent(lo.x, hi.x, lo.y, hi.y, lo.z, hi.z);
    image->SetSpacing(0.5, 1.0, 2.0);
    image->SetOrigin(1.0, 2.0, 3.0);
    vtkNew<Array> values;
    values->SetName("values");
    values->SetNumberOfComponents(components);
    const glm::ivec3 n = hi - lo + 1;
    values->SetNumberOfTuples(vtkIdType(n.x) * n.y * n.z);
    vtkIdType id = 0;
    for (int k = lo.z; k <= hi.z; ++k)
        for (int j = lo.y; j <= hi.y; ++j)
            for (int i = lo.x; i <= hi.x; ++i, ++id)
                for (int c = 0; c < components; ++c)
                    values->SetComponent(id, c, double((i * 7 + j * 13 + k * 31 + c * 5) % 97));
    image->GetPointData()->SetScalars(values);
    return image;
}

enum class Encoding { AppendedBase64Zlib, AppendedRaw, InlineBinary, Ascii };

void writeVti(vtkImageData* image, const std::string& path, Encoding encoding) {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    switch (encoding) {
        case Encoding::AppendedBase64Zlib:
            writer->SetDataModeToAppended();
            break;
        case Encoding::AppendedRaw:
            writer->SetDataModeToAppended();
            writer->EncodeAppendedDataOff();
            writer->SetCompressorTypeToNone();
            break;
        case Encoding::InlineBinary:
            writer->SetDataModeToBinary();
            writer->SetCompressorTypeToNone();
            break;
        case Encoding::Ascii:
            writer->SetDataModeToAscii();
            break;
    }
    ASSERT_EQ(writer->Write(), 1);
}

void expectPieceOfWhole(const std::string& path, const VoxelBox& box) {
    SCOPED_TRACE(path);
    const auto whole = readVtkVolume(path, VolumeReadOptions{});
    const auto grid = readVtkVolumePart(path, VolumeReadOptions{}, "VolumeSource", nullptr);
    ASSERT_TRUE(grid);
    EXPECT_TRUE(grid->bytes.empty());
    EXPECT_EQ(grid->dimensions, whole->dimensions);
    EXPECT_EQ(grid->format, whole->format);
    EXPECT_EQ(grid->components, whole->components);
    EXPECT_EQ(grid->fieldName, whole->fieldName);
    EXPECT_EQ(grid->origin, whole->origin);
    EXPECT_EQ(grid->spacing, whole->spacing);
    const auto piece = readVtkVolumePart(path, VolumeReadOptions{}, "VolumeSource", &box);
    ASSERT_TRUE(piece);
    const auto expected = whole->cropped(box);
    EXPECT_EQ(piece->dimensions, box.size());
    EXPECT_EQ(piece->format, expected->format);
    EXPECT_TRUE(piece->bytes == expected->bytes);
    EXPECT_EQ(piece->origin, expected->origin);
    EXPECT_EQ(piece->valueRange, expected->valueRange);
    ASSERT_TRUE(piece->piece);
    EXPECT_EQ(piece->piece->offset, box.lo);
    EXPECT_EQ(piece->piece->wholeDimensions, whole->dimensions);
    // Through the registry, as VolumeSource reads it.
    bool partial = false;
    const auto viaRegistry =
        readVolumePiece(path, VolumeReadOptions{}, "VolumeSource", box, partial);
    EXPECT_TRUE(partial);
    EXPECT_TRUE(viaRegistry->bytes == expected->bytes);
}

TEST(VtkVolumePieces, ABoxReadAloneIsTheWholeVolumeCropped) {
    TempDir dir;
    const glm::ivec3 lo(0), hi(kNx - 1, kNy - 1, kNz - 1);
    const VoxelBox box{{1, 2, 1}, {5, 4, 3}};
    const struct {
        const char* name;
        Encoding encoding;
    } encodings[] = {{"zlib", Encoding::AppendedBase64Zlib},
                     {"raw", Encoding::AppendedRaw},
                     {"inline", Encoding::InlineBinary},
                     {"ascii", Encoding::Ascii}};
    for (const auto& e : encodings) {
        const std::string f = dir.file(std::string("f_") + e.name + ".vti");
        writeVti(makeImage<vtkFloatArray>(lo, hi, 1), f, e.encoding);
        expectPieceOfWhole(f, box);
    }
    const std::string u8 = dir.file("u8.vti");
    writeVti(makeImage<vtkUnsignedCharArray>(lo, hi, 1), u8, Encoding::AppendedRaw);
    expectPieceOfWhole(u8, box);
    const std::string s16 = dir.file("s16.vti");  // converted to float32
    writeVti(makeImage<vtkShortArray>(lo, hi, 1), s16, Encoding::AppendedBase64Zlib);
    expectPieceOfWhole(s16, box);
    const std::string v = dir.file("vectors.vti");
    writeVti(makeImage<vtkFloatArray>(lo, hi, 3), v, Encoding::AppendedRaw);
    expectPieceOfWhole(v, VoxelBox{{0, 0, 2}, {6, 4, 5}});
    // An extent that does not start at 0: the box is in the grid's own indices.
    const std::string moved = dir.file("moved.vti");
    writeVti(makeImage<vtkFloatArray>({3, -2, 10}, {3 + kNx - 1, -2 + kNy - 1, 10 + kNz - 1}, 1),
             moved, Encoding::AppendedRaw);
    expectPieceOfWhole(moved, box);
}

TEST(VtkVolumePieces, APvtiPieceReadsThePiecesItOverlaps) {
    TempDir dir;
    const glm::ivec3 hi(kNx - 1, kNy - 1, kNz - 1);
    // Two pieces sharing the plane z = 2, as VTK's point extents do.
    writeVti(makeImage<vtkFloatArray>({0, 0, 0}, {hi.x, hi.y, 2}, 1), dir.file("p_0.vti"),
             Encoding::AppendedBase64Zlib);
    writeVti(makeImage<vtkFloatArray>({0, 0, 2}, hi, 1), dir.file("p_1.vti"),
             Encoding::AppendedRaw);
    const std::string pvti = dir.file("p.pvti");
    std::ofstream(pvti) << "<?xml version=\"1.0\"?>\n"
                           "<VTKFile type=\"PImageData\" version=\"0.1\" "
                           "byte_order=\"LittleEndian\" header_type=\"UInt32\">\n"
                           "  <PImageData WholeExtent=\"0 6 0 4 0 5\" GhostLevel=\"0\" "
                           "Origin=\"1 2 3\" Spacing=\"0.5 1 2\">\n"
                           "    <PPointData Scalars=\"values\">\n"
                           "      <PDataArray type=\"Float32\" Name=\"values\"/>\n"
                           "    </PPointData>\n"
                           "    <Piece Extent=\"0 6 0 4 0 2\" Source=\"p_0.vti\"/>\n"
                           "    <Piece Extent=\"0 6 0 4 2 5\" Source=\"p_1.vti\"/>\n"
                           "  </PImageData>\n"
                           "</VTKFile>\n";
    expectPieceOfWhole(pvti, VoxelBox{{0, 0, 0}, {6, 4, 1}});  // the first piece only
    expectPieceOfWhole(pvti, VoxelBox{{2, 1, 1}, {4, 3, 4}});  // across both
    expectPieceOfWhole(pvti, VoxelBox{{0, 0, 3}, {6, 4, 5}});  // the second only
}

void writeMetaImage(vtkImageData* image, const std::string& path, bool compressed) {
    vtkNew<vtkMetaImageWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    writer->SetCompression(compressed);
    writer->Write();
}

// Big-endian 16-bit values after junk, found from the end (HeaderSize = -1), with a rotation.
std::string bigEndianShorts(int nx, int ny, int nz) {
    std::string bytes = "junk before the voxels";
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const auto v = static_cast<std::uint16_t>(std::int16_t(i * 300 - j * 700 + k));
                bytes += static_cast<char>(v >> 8);
                bytes += static_cast<char>(v & 0xff);
            }
    return bytes;
}

TEST(VtkVolumePieces, MetaImageRawDataIsReadInPart) {
    TempDir dir;
    const glm::ivec3 lo(0), hi(kNx - 1, kNy - 1, kNz - 1);
    const VoxelBox box{{1, 2, 1}, {5, 4, 3}};
    const std::string mhd = dir.file("f.mhd");  // with f.raw beside it
    writeMetaImage(makeImage<vtkFloatArray>(lo, hi, 1), mhd, false);
    expectPieceOfWhole(mhd, box);
    const std::string mha = dir.file("u8.mha");  // LOCAL: the voxels follow the header
    writeMetaImage(makeImage<vtkUnsignedCharArray>(lo, hi, 1), mha, false);
    expectPieceOfWhole(mha, box);
    const std::string vectors = dir.file("v.mha");
    writeMetaImage(makeImage<vtkFloatArray>(lo, hi, 3), vectors, false);
    expectPieceOfWhole(vectors, VoxelBox{{0, 0, 2}, {6, 4, 5}});
    {
        std::ofstream(dir.file("s.raw"), std::ios::binary) << bigEndianShorts(kNx, kNy, kNz);
        std::ofstream(dir.file("s.mhd"))
            << "ObjectType = Image\nNDims = 3\nDimSize = 7 5 6\nElementType = MET_SHORT\n"
               "ElementSpacing = 0.5 1 2\nOffset = 1 2 3\n"
               "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nBinaryData = True\n"
               "BinaryDataByteOrderMSB = True\nHeaderSize = -1\nElementDataFile = s.raw\n";
        expectPieceOfWhole(dir.file("s.mhd"), box);  // converted to float32, rotated
    }
    // Compressed voxels are read whole.
    const std::string zipped = dir.file("z.mha");
    writeMetaImage(makeImage<vtkFloatArray>(lo, hi, 1), zipped, true);
    EXPECT_FALSE(readVtkVolumePart(zipped, VolumeReadOptions{}, "VolumeSource", &box));
    bool partial = true;
    const auto whole = readVolumePiece(zipped, VolumeReadOptions{}, "VolumeSource", box, partial);
    EXPECT_FALSE(partial);
    EXPECT_EQ(whole->dimensions, box.size());
}

TEST(VtkVolumePieces, FormatsVtkReadsWholeAreLeftToTheWholeReader) {
    TempDir dir;
    const VoxelBox box{{0, 0, 0}, {1, 1, 1}};
    for (const char* name : {"a.vtk", "a.vtu", "a.vtm", "a.pvd"})
        EXPECT_FALSE(readVtkVolumePart(dir.file(name), VolumeReadOptions{}, "VolumeSource", &box))
            << name;
    // A broken file is refused as the whole reader refuses it, naming the file.
    const std::string cut = dir.file("cut.vti");
    std::ofstream(cut) << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\"";
    try {
        readVtkVolumePart(cut, VolumeReadOptions{}, "VolumeSource", nullptr);
        FAIL() << "a cut file was read";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("VolumeSource: '" + cut + "'"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace strata
