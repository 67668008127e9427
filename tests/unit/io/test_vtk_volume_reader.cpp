#include "io/vtk_volume_reader.h"

#include <gtest/gtest.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkMetaImageWriter.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkShortArray.h>
#include <vtkSmartPointer.h>
#include <vtkStructuredPointsWriter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnsignedShortArray.h>
#include <vtkXMLImageDataWriter.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

#include "core/logging.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;

constexpr int kNx = 5, kNy = 4, kNz = 3;
constexpr int kVoxels = kNx * kNy * kNz;

// Values a legacy ASCII file (printed with 6 significant digits) still holds exactly.
float scalarAt(int i, int j, int k) {
    return 0.25f * static_cast<float>(i + kNx * (j + kNy * k)) - 3.0f;
}
glm::vec3 vectorAt(int i, int j, int k) {
    return glm::vec3(static_cast<float>(i), 0.5f * static_cast<float>(j), -static_cast<float>(k));
}

vtkSmartPointer<vtkImageData> makeGrid() {
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(kNx, kNy, kNz);
    image->SetSpacing(0.5, 1.0, 2.0);
    image->SetOrigin(1.0, 2.0, 3.0);
    vtkNew<vtkFloatArray> scalars;
    scalars->SetName("scalars");
    scalars->SetNumberOfTuples(kVoxels);
    vtkNew<vtkFloatArray> vectors;
    vectors->SetName("vectors");
    vectors->SetNumberOfComponents(3);
    vectors->SetNumberOfTuples(kVoxels);
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                const vtkIdType id = i + kNx * (j + kNy * k);
                scalars->SetValue(id, scalarAt(i, j, k));
                const glm::vec3 v = vectorAt(i, j, k);
                vectors->SetTypedTuple(id, &v.x);
            }
        }
    }
    image->GetPointData()->SetScalars(scalars);
    image->GetPointData()->SetVectors(vectors);
    return image;
}

void writeVti(vtkImageData* image, const std::string& path) {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    ASSERT_EQ(writer->Write(), 1);
}

void writeLegacy(vtkImageData* image, const std::string& path, bool binary) {
    vtkNew<vtkStructuredPointsWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    if (binary) {
        writer->SetFileTypeToBinary();
    } else {
        writer->SetFileTypeToASCII();
    }
    ASSERT_EQ(writer->Write(), 1);
}

void writeMetaImage(vtkImageData* image, const std::string& path, bool compressed) {
    vtkNew<vtkMetaImageWriter> writer;
    writer->SetInputData(image);
    writer->SetFileName(path.c_str());
    writer->SetCompression(compressed);
    writer->Write();
}

void expectGridGeometry(const Volume& v) {
    EXPECT_EQ(v.dimensions, glm::ivec3(kNx, kNy, kNz));
    EXPECT_EQ(v.spacing, glm::dvec3(0.5, 1.0, 2.0));
    EXPECT_EQ(v.origin, glm::dvec3(1.0, 2.0, 3.0));
}

void expectScalars(const Volume& v) {
    expectGridGeometry(v);
    EXPECT_EQ(v.components, 1);
    EXPECT_EQ(v.format, VoxelFormat::Float32);
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                ASSERT_EQ(v.value(i, j, k), scalarAt(i, j, k)) << i << " " << j << " " << k;
            }
        }
    }
    EXPECT_EQ(v.valueRange, glm::dvec2(scalarAt(0, 0, 0), scalarAt(kNx - 1, kNy - 1, kNz - 1)));
    EXPECT_EQ(v.nonFiniteCount, 0u);
}

// One writer per row; every format must give back the same grid.
struct FormatCase {
    const char* name;
    const char* file;
    std::function<void(vtkImageData*, const std::string&)> write;
};

class VolumeFormats : public ::testing::TestWithParam<FormatCase> {};

TEST_P(VolumeFormats, ReadsGridAndBothFields) {
    TempDir dir;
    const std::string path = dir.file(GetParam().file);
    GetParam().write(makeGrid(), path);

    const auto scalars = readVtkVolume(path, "");
    EXPECT_EQ(scalars->fieldName, "scalars");
    expectScalars(*scalars);
    EXPECT_EQ(scalars->orientation, glm::dmat3(1.0));

    const auto vectors = readVtkVolume(path, "vectors");
    expectGridGeometry(*vectors);
    EXPECT_EQ(vectors->fieldName, "vectors");
    EXPECT_EQ(vectors->components, 3);
    double maxMagnitude = 0;
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                const glm::vec3 expected = vectorAt(i, j, k);
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(vectors->value(i, j, k, c), expected[c]);
                }
                maxMagnitude = std::max(maxMagnitude, glm::length(glm::dvec3(expected)));
            }
        }
    }
    EXPECT_EQ(vectors->valueRange.x, 0.0);
    EXPECT_DOUBLE_EQ(vectors->valueRange.y, maxMagnitude);

    EXPECT_EQ(errorMessage([&] { readVtkVolume(path, "speed"); }),
              "VolumeSource: '" + path + "': field 'speed' not found (fields: scalars, vectors)");
}

INSTANTIATE_TEST_SUITE_P(Io, VolumeFormats,
                         ::testing::Values(FormatCase{"Vti", "grid.vti", writeVti},
                                           FormatCase{"LegacyBinary", "grid.vtk",
                                                      [](vtkImageData* i, const std::string& p) {
                                                          writeLegacy(i, p, true);
                                                      }},
                                           FormatCase{"LegacyAscii", "grid.vtk",
                                                      [](vtkImageData* i, const std::string& p) {
                                                          writeLegacy(i, p, false);
                                                      }}),
                         [](const auto& row) { return std::string(row.param.name); });

TEST(VtkVolumeReader, MetaImageRawAndCompressed) {
    TempDir dir;
    for (bool compressed : {false, true}) {
        const std::string path = dir.file(compressed ? "z.mhd" : "raw.mhd");
        writeMetaImage(makeGrid(), path, compressed);
        const auto v = readVtkVolume(path, "");
        // MetaImage has no array names; VTK calls the one array "MetaImage".
        EXPECT_EQ(v->fieldName, "MetaImage");
        expectScalars(*v);
    }
}

#ifdef STRATA_HAVE_ZLIB
// A CompressedDataSize that understates the zlib stream (VTK's frog example, frogtissue.mhd,
// claims 260020 of its 262087 bytes): the rest of the file completes the stream, so the volume
// is read from the whole stream, every voxel (big-endian 16-bit here, so the bytes are swapped
// too), with a warning naming both sizes. A stream that the rest of the file does not complete
// keeps the error for the size the header claims.
TEST(VtkVolumeReader, MetaImageWhoseCompressedDataSizeUnderstatesTheStream) {
    TempDir dir;
    const glm::ivec3 dims(17, 13, 11);
    std::vector<std::uint8_t> bigEndian;
    for (int n = 0; n < dims.x * dims.y * dims.z; ++n) {
        const auto v = static_cast<std::uint16_t>((n * 7919) % 65521);
        bigEndian.push_back(static_cast<std::uint8_t>(v >> 8));
        bigEndian.push_back(static_cast<std::uint8_t>(v & 0xff));
    }
    uLongf size = compressBound(static_cast<uLong>(bigEndian.size()));
    std::vector<std::uint8_t> zipped(size);
    ASSERT_EQ(
        compress2(zipped.data(), &size, bigEndian.data(), static_cast<uLong>(bigEndian.size()), 9),
        Z_OK);
    zipped.resize(size);
    ASSERT_GT(zipped.size(), 300u);
    const auto write = [&](const std::string& name, std::size_t bytes, std::size_t claimed) {
        std::ofstream(dir.file(name + ".zraw"), std::ios::binary)
            .write(reinterpret_cast<const char*>(zipped.data()), std::streamsize(bytes));
        test::writeText(dir.file(name + ".mhd"),
                        "ObjectType = Image\nNDims = 3\nBinaryData = True\n"
                        "BinaryDataByteOrderMSB = True\nCompressedData = True\n"
                        "CompressedDataSize = " +
                            std::to_string(claimed) +
                            "\nDimSize = 17 13 11\nElementType = MET_USHORT\n"
                            "ElementDataFile = " +
                            name + ".zraw\n");
        return dir.file(name + ".mhd");
    };
    const std::string understated = write("understated", zipped.size(), zipped.size() - 200);
    ScopedLogCapture log;
    const auto v = readVtkVolume(understated, "");
    ASSERT_EQ(v->dimensions, dims);
    ASSERT_EQ(v->format, VoxelFormat::UInt16);
    for (int n = 0; n < dims.x * dims.y * dims.z; ++n) {
        ASSERT_EQ(v->value(n % dims.x, (n / dims.x) % dims.y, n / (dims.x * dims.y)),
                  (n * 7919) % 65521)
            << "voxel " << n;
    }
    ASSERT_EQ(log.count(LogLevel::Warn), 1);
    EXPECT_EQ(log.messages()[0].text,
              "'" + understated + "': CompressedDataSize = " + std::to_string(zipped.size() - 200) +
                  " is less than the zlib stream in 'understated.zraw' (" +
                  std::to_string(zipped.size()) + " bytes); the whole stream was read");

    // Cut short for real: the file ends 100 bytes before the stream does.
    const std::string cut = write("cut", zipped.size() - 100, zipped.size() - 200);
    const std::string message = errorMessage([&] { readVtkVolume(cut, ""); });
    EXPECT_NE(message.find("the compressed voxel data in 'cut.zraw' is corrupt or cut short"),
              std::string::npos)
        << message;
}
#endif

TEST(VtkVolumeReader, MetaImageTransformMatrixBecomesOrientation) {
    TempDir dir;
    std::vector<std::uint16_t> voxels(2 * 3 * 4);
    for (std::size_t n = 0; n < voxels.size(); ++n) {
        voxels[n] = static_cast<std::uint16_t>(1000 + n);
    }
    {
        std::ofstream raw(dir.file("rotated.raw"), std::ios::binary);
        raw.write(reinterpret_cast<const char*>(voxels.data()),
                  static_cast<std::streamsize>(voxels.size() * 2));
    }
    test::writeText(
        dir.file("rotated.mhd"),
        "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
        "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 10 20 30\n"
        "ElementSpacing = 0.5 0.25 2\nDimSize = 2 3 4\nElementType = MET_USHORT\n"
        "ElementDataFile = rotated.raw\n");
    const auto v = readVtkVolume(dir.file("rotated.mhd"), "");
    // The matrix lists the direction of axis 0 first: x runs along +y, y along -x.
    EXPECT_EQ(v->orientation[0], glm::dvec3(0, 1, 0));
    EXPECT_EQ(v->orientation[1], glm::dvec3(-1, 0, 0));
    EXPECT_EQ(v->orientation[2], glm::dvec3(0, 0, 1));
    EXPECT_EQ(v->origin, glm::dvec3(10, 20, 30));
    EXPECT_EQ(v->spacing, glm::dvec3(0.5, 0.25, 2));
    EXPECT_EQ(v->format, VoxelFormat::UInt16);
    EXPECT_EQ(v->value(1, 2, 3), 1000 + 1 + 2 * 2 + 3 * 6);
    // world = origin + orientation * (index * spacing)
    const glm::dvec4 corner = v->indexToWorld() * glm::dvec4(1, 1, 0, 1);
    EXPECT_EQ(glm::dvec3(corner), glm::dvec3(10 - 0.25, 20 + 0.5, 30));
}

TEST(VtkVolumeReader, VtiDirectionAndShiftedExtent) {
    TempDir dir;
    auto image = makeGrid();
    image->SetExtent(2, 2 + kNx - 1, 0, kNy - 1, 1, kNz);
    image->SetDirectionMatrix(0, 0, 1, 1, 0, 0, 0, 1, 0);  // row-major: x -> +y, y -> +z, z -> +x
    writeVti(image, dir.file("moved.vti"));
    const auto v = readVtkVolume(dir.file("moved.vti"), "scalars");
    EXPECT_EQ(v->dimensions, glm::ivec3(kNx, kNy, kNz));
    EXPECT_EQ(v->orientation[0], glm::dvec3(0, 1, 0));
    EXPECT_EQ(v->orientation[1], glm::dvec3(0, 0, 1));
    EXPECT_EQ(v->orientation[2], glm::dvec3(1, 0, 0));
    // The first voxel sits at index (2, 0, 1): origin + D * (2 * 0.5, 0, 1 * 2).
    EXPECT_EQ(v->origin, glm::dvec3(1.0 + 2.0, 2.0 + 1.0, 3.0));
}

TEST(VtkVolumeReader, EmptyFieldWithoutActiveScalarsTakesTheFirstArray) {
    TempDir dir;
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(2, 2, 2);
    for (const char* name : {"density", "pressure"}) {
        vtkNew<vtkFloatArray> a;
        a->SetName(name);
        a->SetNumberOfTuples(8);
        a->Fill(name[0] == 'd' ? 1.0 : 2.0);
        image->GetPointData()->AddArray(a);
    }
    writeVti(image, dir.file("two.vti"));
    const auto v = readVtkVolume(dir.file("two.vti"), "");
    EXPECT_EQ(v->fieldName, "density");
    EXPECT_EQ(v->value(1, 1, 1), 1.0);
    EXPECT_EQ(readVtkVolume(dir.file("two.vti"), "pressure")->value(0, 0, 0), 2.0);
}

TEST(VtkVolumeReader, IntegerTypes) {
    TempDir dir;
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(4, 2, 1);
    vtkNew<vtkUnsignedCharArray> u8;
    u8->SetName("u8");
    vtkNew<vtkUnsignedShortArray> u16;
    u16->SetName("u16");
    vtkNew<vtkShortArray> s16;
    s16->SetName("s16");
    vtkNew<vtkDoubleArray> f64;
    f64->SetName("f64");
    for (int n = 0; n < 8; ++n) {
        u8->InsertNextValue(static_cast<unsigned char>(250 + n % 6));
        u16->InsertNextValue(static_cast<unsigned short>(60000 + n));
        s16->InsertNextValue(static_cast<short>(-300 * n));
        f64->InsertNextValue(0.1 * n);
    }
    for (vtkDataArray* a : std::initializer_list<vtkDataArray*>{u8, u16, s16, f64}) {
        image->GetPointData()->AddArray(a);
    }
    writeVti(image, dir.file("types.vti"));
    writeLegacy(image, dir.file("types.vtk"), true);

    for (const char* file : {"types.vti", "types.vtk"}) {
        SCOPED_TRACE(file);
        const auto a = readVtkVolume(dir.file(file), "u8");
        EXPECT_EQ(a->format, VoxelFormat::UInt8);
        ASSERT_EQ(a->bytes.size(), 8u);
        EXPECT_EQ(a->value(3, 1, 0), 250 + 7 % 6);
        EXPECT_EQ(a->valueRange, glm::dvec2(250, 255));

        const auto b = readVtkVolume(dir.file(file), "u16");
        EXPECT_EQ(b->format, VoxelFormat::UInt16);
        ASSERT_EQ(b->bytes.size(), 16u);
        EXPECT_EQ(b->value(3, 1, 0), 60007);

        // Signed 16-bit has no Volume format: float32 holds it exactly.
        const auto c = readVtkVolume(dir.file(file), "s16");
        EXPECT_EQ(c->format, VoxelFormat::Float32);
        EXPECT_EQ(c->value(3, 1, 0), -2100);

        const auto d = readVtkVolume(dir.file(file), "f64");
        EXPECT_EQ(d->format, VoxelFormat::Float32);
        EXPECT_EQ(d->value(2, 0, 0), static_cast<float>(0.2));
    }
}

TEST(VtkVolumeReader, ComponentCounts) {
    TempDir dir;
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(2, 1, 1);
    for (int components : {2, 4, 9}) {
        vtkNew<vtkFloatArray> a;
        a->SetName(("c" + std::to_string(components)).c_str());
        a->SetNumberOfComponents(components);
        a->SetNumberOfTuples(2);
        for (int n = 0; n < 2 * components; ++n) {
            a->SetValue(n, static_cast<float>(n));
        }
        image->GetPointData()->AddArray(a);
    }
    const std::string path = dir.file("components.vti");
    writeVti(image, path);
    EXPECT_EQ(readVtkVolume(path, "c2")->components, 2);
    const auto rgba = readVtkVolume(path, "c4");
    EXPECT_EQ(rgba->components, 4);
    EXPECT_EQ(rgba->value(1, 0, 0, 3), 7.0);
    EXPECT_EQ(errorMessage([&] { readVtkVolume(path, "c9"); }),
              "VolumeSource: '" + path + "': field 'c9' has 9 components (1 to 4 supported)");
}

TEST(VtkVolumeReader, NonFiniteVoxelsAreCountedAndWarnedOnce) {
    TempDir dir;
    auto image = makeGrid();
    auto* scalars = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("scalars"));
    scalars->SetValue(0, std::numeric_limits<float>::quiet_NaN());
    scalars->SetValue(7, std::numeric_limits<float>::infinity());
    scalars->SetValue(kVoxels - 1, -std::numeric_limits<float>::infinity());
    const std::string path = dir.file("holes.vti");
    writeVti(image, path);

    ScopedLogCapture log;
    const auto v = readVtkVolume(path, "scalars");
    EXPECT_EQ(v->nonFiniteCount, 3u);
    EXPECT_TRUE(std::isnan(v->value(0, 0, 0)));
    EXPECT_TRUE(std::isinf(v->value(2, 1, 0)));
    // The range covers only finite voxels: the first and last are gone.
    EXPECT_EQ(v->valueRange, glm::dvec2(scalarAt(1, 0, 0), scalarAt(kNx - 2, kNy - 1, kNz - 1)));
    ASSERT_EQ(log.count(LogLevel::Warn), 1);
    EXPECT_EQ(log.messages()[0].source, "VolumeSource");
    EXPECT_EQ(log.messages()[0].text,
              "'" + path + "': 3 voxels are NaN or Inf; they are treated as empty");
}

TEST(VtkVolumeReader, MissingFileAndUnsupportedExtension) {
    TempDir dir;
    const std::string missing = dir.file("x.vtk");
    EXPECT_EQ(errorMessage([&] { readVtkVolume(missing, ""); }),
              "VolumeSource: '" + missing + "': file not found");
    const std::string raw = dir.file("x.raw");
    test::writeText(raw, "0000");
    EXPECT_EQ(errorMessage([&] { readVtkVolume(raw, "", "vol"); }),
              "vol: '" + raw +
                  "': unsupported file type '.raw' (supported: .vtk, .vti, .mha, .mhd, "
                  ".vtu, .pvtu, .vtr, .pvtr, .vts, .pvts, .pvti, .pvtp, .vtm, .pvd)");
}

// Every broken file must throw without VTK or metaio printing anything on the way.
class QuietFailure : public ::testing::Test {
protected:
    std::string failWith(const std::string& path, const std::string& field = "") {
        ::testing::internal::CaptureStderr();
        ::testing::internal::CaptureStdout();
        std::string message = errorMessage([&] { readVtkVolume(path, field); });
        const std::string out = ::testing::internal::GetCapturedStdout();
        const std::string err = ::testing::internal::GetCapturedStderr();
        EXPECT_EQ(err, "");
        EXPECT_EQ(out, "");
        return message;
    }
    TempDir dir_;
};

TEST_F(QuietFailure, TruncatedLegacyBinary) {
    const std::string path = dir_.file("cut.vtk");
    writeLegacy(makeGrid(), path, true);
    test::cutFileToHalf(path);
    // Half the file ends inside the vectors (the scalars come first and take 240 of ~1250 bytes);
    // the check before VTK (legacy_vtk_check.h) says how many bytes the vectors need.
    const std::string expected =
        "VolumeSource: '" + path +
        "': cannot read: expected 60 values of 'vectors' (3 components each, 720 bytes), "
        "the file ends early (142 bytes left)";
    EXPECT_EQ(failWith(path, "vectors"), expected);
    // The scalars before the cut are intact, but a cut file is never half-used.
    EXPECT_EQ(failWith(path, "scalars"), expected);
}

TEST_F(QuietFailure, TruncatedLegacyAscii) {
    const std::string path = dir_.file("cut.vtk");
    writeLegacy(makeGrid(), path, false);
    test::cutFileToHalf(path);
    EXPECT_EQ(failWith(path), "VolumeSource: '" + path +
                                  "': cannot read: expected 60 values of 'vectors' (3 components "
                                  "each), the file ends early (20 bytes left)");
}

TEST_F(QuietFailure, TruncatedVti) {
    const std::string path = dir_.file("cut.vti");
    writeVti(makeGrid(), path);
    test::cutFileToHalf(path);
    const std::string message = failWith(path);
    EXPECT_EQ(message.rfind("VolumeSource: '" + path + "': cannot read: ", 0), 0u) << message;
}

TEST_F(QuietFailure, GarbageFiles) {
    const std::string garbage = "garbage garbage\n\x01\x02 lorem ipsum dolor sit amet\n";
    const std::string vti = dir_.file("g.vti");
    test::writeText(vti, garbage);
    EXPECT_EQ(failWith(vti),
              "VolumeSource: '" + vti +
                  "': cannot read: not a VTK XML image data file (<VTKFile type=\"ImageData\">)");
    const std::string vtk = dir_.file("g.vtk");
    test::writeText(vtk, garbage);
    EXPECT_EQ(failWith(vtk), "VolumeSource: '" + vtk +
                                 "': cannot read: not a legacy VTK data file (it must start with "
                                 "'# vtk DataFile Version')");
    const std::string mhd = dir_.file("g.mhd");
    test::writeText(mhd, garbage);
    EXPECT_EQ(failWith(mhd),
              "VolumeSource: '" + mhd +
                  "': cannot read: not a MetaImage header: line 1 is not 'Key = Value'");
}

TEST_F(QuietFailure, LegacyPolyDataIsNotAVolume) {
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkPolyDataWriter> writer;
    writer->SetInputData(poly);
    const std::string path = dir_.file("poly.vtk");
    writer->SetFileName(path.c_str());
    writer->Write();
    EXPECT_EQ(failWith(path), "VolumeSource: '" + path +
                                  "': cannot read: the file holds a vtkPolyData, not image data "
                                  "(DATASET STRUCTURED_POINTS)");
}

TEST_F(QuietFailure, TruncatedMetaImage) {
    const std::string raw = dir_.file("u.mhd");
    writeMetaImage(makeGrid(), raw, false);
    test::cutFileToHalf(dir_.file("u.raw"));
    EXPECT_EQ(failWith(raw),
              "VolumeSource: '" + raw +
                  "': cannot read: expected 240 bytes of voxel data in 'u.raw', found 120: "
                  "the file ends early");

    const std::string zipped = dir_.file("z.mhd");
    writeMetaImage(makeGrid(), zipped, true);
    test::cutFileToHalf(dir_.file("z.zraw"));
    const std::string message = failWith(zipped);
    EXPECT_EQ(message.rfind("VolumeSource: '" + zipped + "': cannot read: expected ", 0), 0u)
        << message;
    EXPECT_NE(message.find("bytes of compressed voxel data in 'z.zraw'"), std::string::npos)
        << message;

    std::filesystem::remove(dir_.file("u.raw"));
    EXPECT_EQ(failWith(raw), "VolumeSource: '" + raw +
                                 "': cannot read: data file 'u.raw' (ElementDataFile) not found");
}

TEST(VtkVolumeReaderRealData, Carotid) {
    const auto path = test::sharedFile("flow/carotid.vtk");
    if (path.empty()) {
        GTEST_SKIP() << "shared data (flow/carotid.vtk) not available";
    }
    const auto v = readVtkVolume(path.string(), "scalars");
    EXPECT_EQ(v->dimensions, glm::ivec3(76, 49, 45));
    EXPECT_EQ(v->spacing, glm::dvec3(1.0));
    EXPECT_EQ(v->origin, glm::dvec3(100, 80, 1));
    EXPECT_EQ(v->components, 1);
    EXPECT_EQ(v->valueRange.x, 0.0);
    EXPECT_NEAR(v->valueRange.y, 580.0, 0.5);
    EXPECT_EQ(v->nonFiniteCount, 0u);
    EXPECT_EQ(readVtkVolume(path.string(), "vectors")->components, 3);
    EXPECT_EQ(errorMessage([&] { readVtkVolume(path.string(), "speed"); }),
              "VolumeSource: '" + path.string() +
                  "': field 'speed' not found (fields: scalars, vectors)");
}

TEST(VtkVolumeReaderRealData, AortaMetaImageKeepsItsOrientation) {
    const auto path = test::sharedFile("anatomy/vmtk_aorta/aorta.mha");
    if (path.empty()) {
        GTEST_SKIP() << "shared data (anatomy/vmtk_aorta/aorta.mha) not available";
    }
    const auto v = readVtkVolume(path.string(), "");
    EXPECT_EQ(v->dimensions, glm::ivec3(157, 393, 34));
    // TransformMatrix = -1 0 0 0 -1 0 0 0 1, which VTK 9.1's reader alone would drop.
    EXPECT_EQ(v->orientation,
              glm::dmat3(glm::dvec3(-1, 0, 0), glm::dvec3(0, -1, 0), glm::dvec3(0, 0, 1)));
    EXPECT_NEAR(v->origin.x, -156.445, 1e-9);
    EXPECT_NEAR(v->spacing.z, 1.50009, 1e-9);
}

// VTK's frog example (tissue labels 0 to 29): its CompressedDataSize, 260020, understates the
// 262087-byte stream, and the 996715 voxels past the claimed bytes hold 2670 labelled ones. The
// sum of all labels is that of the whole stream inflated (zlib, Python: 12279472).
TEST(VtkVolumeReaderRealData, FrogTissueReadsItsWholeStream) {
    const auto path = test::sharedFile("anatomy/frog/frogtissue.mhd");
    if (path.empty()) {
        GTEST_SKIP() << "shared data (anatomy/frog/frogtissue.mhd) not available";
    }
    ScopedLogCapture log;
    const auto v = readVtkVolume(path.string(), "");
    EXPECT_EQ(v->dimensions, glm::ivec3(500, 470, 136));
    EXPECT_EQ(v->spacing, glm::dvec3(1.0, 1.0, 1.5));
    ASSERT_EQ(v->format, VoxelFormat::UInt8);
    std::uint64_t sum = 0;
    for (const std::uint8_t b : v->bytes)
        sum += b;
    EXPECT_EQ(sum, 12279472u);
    EXPECT_EQ(v->valueRange, glm::dvec2(0.0, 29.0));
    EXPECT_EQ(log.count(LogLevel::Warn), 1);
}

}  // namespace
}  // namespace strata
