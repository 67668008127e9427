// NRRD reader: attached and detached headers, raw (both byte orders), text and gzip data,
// vector and 2D data, line and byte skips, and malformed or truncated files with the exact
// message. Every voxel value is known: v = 100 i + 10 j + k (+ 1000 c per component).

#include "io/nrrd_reader.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

#ifdef STRATA_HAVE_ZLIB
#include <zlib.h>
#endif

#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

constexpr int kNx = 3, kNy = 2, kNz = 4;

double valueAt(int i, int j, int k, int c = 0) {
    return 100.0 * i + 10.0 * j + k + 1000.0 * c;
}

// x fastest (NRRD's first axis), components before x when there are several.
template <typename T>
std::string rawBytes(int components, bool bigEndian) {
    std::string out;
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                for (int c = 0; c < components; ++c) {
                    T v = static_cast<T>(valueAt(i, j, k, c));
                    char b[sizeof(T)];
                    std::memcpy(b, &v, sizeof(T));
                    if (bigEndian == (std::endian::native == std::endian::little)) {
                        std::reverse(b, b + sizeof(T));
                    }
                    out.append(b, sizeof(T));
                }
            }
        }
    }
    return out;
}

std::string textValues() {
    std::ostringstream s;
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i)
                s << valueAt(i, j, k) << (i + 1 < kNx ? " " : "\n");
        }
    }
    return s.str();
}

const std::string kGeometry =
    "space: left-posterior-superior\n"
    "space directions: (0.5,0,0) (0.25,1,0) (0,0,2)\n"
    "space origin: (1.5,-2,0.25)\n";

void expectValues(const Volume& v, int component = 0) {
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                ASSERT_EQ(v.value(i, j, k, component), valueAt(i, j, k, component))
                    << i << "," << j << "," << k;
            }
        }
    }
}

void expectGeometry(const Volume& v) {
    EXPECT_EQ(v.origin, glm::dvec3(1.5, -2.0, 0.25));
    const glm::dvec4 corner = v.indexToWorld() * glm::dvec4(1, 1, 1, 1);
    EXPECT_NEAR(corner.x, 1.5 + 0.5 + 0.25, 1e-12);
    EXPECT_NEAR(corner.y, -2.0 + 1.0, 1e-12);
    EXPECT_NEAR(corner.z, 0.25 + 2.0, 1e-12);
}

TEST(NrrdReader, AttachedRawFloatLittleEndian) {
    TempDir dir;
    const std::string path = dir.file("a.nrrd");
    writeText(path, "NRRD0004\n# a comment\ntype: float\ndimension: 3\nsizes: 3 2 4\n" + kGeometry +
                        "endian: little\nencoding: raw\nunits:=mm\n\n" + rawBytes<float>(1, false));
    const auto v = readNrrd(path, "");
    ASSERT_EQ(v->dimensions, glm::ivec3(kNx, kNy, kNz));
    EXPECT_EQ(v->format, VoxelFormat::Float32);
    EXPECT_EQ(v->fieldName, "values");
    expectValues(*v);
    expectGeometry(*v);
}

TEST(NrrdReader, BigEndianUInt16KeepsItsFormat) {
    TempDir dir;
    const std::string path = dir.file("b.nrrd");
    writeText(path,
              "NRRD0005\ntype: unsigned short\ndimension: 3\nsizes: 3 2 4\nspacings: 2 nan 0.5\n"
              "endian: big\nencoding: raw\n\n" +
                  rawBytes<std::uint16_t>(1, true));
    const auto v = readNrrd(path, "");
    EXPECT_EQ(v->format, VoxelFormat::UInt16);
    expectValues(*v);
    EXPECT_EQ(v->spacing, glm::dvec3(2.0, 1.0, 0.5));  // nan spacing means unknown: 1
    EXPECT_EQ(v->orientation, glm::dmat3(1.0));
}

TEST(NrrdReader, SignedAndWideTypesBecomeFloat) {
    TempDir dir;
    const std::string a = dir.file("short.nrrd"), b = dir.file("double.nrrd");
    writeText(a,
              "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 4\nendian: big\nencoding: raw\n\n" +
                  rawBytes<std::int16_t>(1, true));
    writeText(
        b, "NRRD0004\ntype: double\ndimension: 3\nsizes: 3 2 4\nendian: little\nencoding: raw\n\n" +
               rawBytes<double>(1, false));
    for (const auto& path : {a, b}) {
        const auto v = readNrrd(path, "");
        EXPECT_EQ(v->format, VoxelFormat::Float32) << path;
        expectValues(*v);
    }
}

TEST(NrrdReader, TextData) {
    TempDir dir;
    const std::string path = dir.file("t.nrrd");
    writeText(path, "NRRD0004\ntype: int\ndimension: 3\nsizes: 3 2 4\nencoding: ascii\n\n" +
                        textValues());
    expectValues(*readNrrd(path, ""));
}

TEST(NrrdReader, VectorDataHasALeadingComponentAxis) {
    TempDir dir;
    const std::string a = dir.file("kinds.nrrd"), b = dir.file("directions.nrrd");
    writeText(a,
              "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 3 2 4\n"
              "kinds: 3-vector domain domain domain\nendian: little\nencoding: raw\n\n" +
                  rawBytes<float>(3, false));
    writeText(b,
              "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 3 2 4\nspace dimension: 3\n"
              "space directions: none (0.5,0,0) (0.25,1,0) (0,0,2)\nspace origin: (1.5,-2,0.25)\n"
              "endian: little\nencoding: raw\n\n" +
                  rawBytes<float>(3, false));
    for (const auto& path : {a, b}) {
        const auto v = readNrrd(path, "");
        ASSERT_EQ(v->components, 3) << path;
        ASSERT_EQ(v->dimensions, glm::ivec3(kNx, kNy, kNz));
        for (int c = 0; c < 3; ++c)
            expectValues(*v, c);
    }
    expectGeometry(*readNrrd(b, ""));
}

TEST(NrrdReader, TwoDimensionalDataIsOneVoxelThick) {
    TempDir dir;
    const std::string path = dir.file("slice.nrrd");
    writeText(path, "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 3 2\nencoding: raw\n\n" +
                        rawBytes<std::uint8_t>(1, false).substr(0, 6));
    const auto v = readNrrd(path, "");
    EXPECT_EQ(v->dimensions, glm::ivec3(3, 2, 1));
    EXPECT_EQ(v->format, VoxelFormat::UInt8);
    EXPECT_EQ(v->value(2, 1, 0), valueAt(2, 1, 0));
}

TEST(NrrdReader, DetachedHeaderWithLineAndByteSkip) {
    TempDir dir;
    writeText(dir.file("data.raw"), "first line\nsecond line\nXYZW" + rawBytes<float>(1, false));
    writeText(dir.file("d.nhdr"), "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\n" +
                                      kGeometry +
                                      "endian: little\nencoding: raw\ndata file: data.raw\n"
                                      "line skip: 2\nbyte skip: 4\n");
    const auto v = readNrrd(dir.file("d.nhdr"), "");
    expectValues(*v);
    expectGeometry(*v);
    // byte skip -1: the data ends the file, whatever precedes it.
    writeText(dir.file("tail.raw"), "some leading bytes" + rawBytes<float>(1, false));
    writeText(dir.file("e.nhdr"),
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\n"
              "endian: little\nencoding: raw\ndatafile: tail.raw\nbyte skip: -1\n");
    expectValues(*readNrrd(dir.file("e.nhdr"), ""));
}

#ifdef STRATA_HAVE_ZLIB
std::string gzipped(const std::string& data) {
    z_stream z{};
    // 15 + 16: a gzip header, as the gzip program writes it.
    EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(deflateBound(&z, static_cast<uLong>(data.size())) + 32, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
    z.avail_in = static_cast<uInt>(data.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

TEST(NrrdReader, GzipData) {
    ASSERT_TRUE(nrrdSupportsGzip());
    TempDir dir;
    const std::string header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\n" + kGeometry +
                               "endian: little\nencoding: gzip\n\n";
    const std::string path = dir.file("g.nrrd");
    const std::string compressed = gzipped(rawBytes<float>(1, false));
    writeText(path, header + compressed);
    const auto v = readNrrd(path, "");
    expectValues(*v);
    expectGeometry(*v);

    const std::string cut = dir.file("cut.nrrd");
    writeText(cut, header + compressed.substr(0, compressed.size() / 2));
    EXPECT_EQ(errorMessage([&] {
                  readNrrd(cut, "");
              }).rfind("VolumeSource: '" + cut + "': the gzip data holds ", 0),
              0u);
    EXPECT_NE(errorMessage([&] { readNrrd(cut, ""); })
                  .find(" bytes, expected 96 (the file is "
                        "truncated)"),
              std::string::npos);
    const std::string corrupt = dir.file("corrupt.nrrd");
    writeText(corrupt, header + "this is not gzip data at all");
    EXPECT_EQ(errorMessage([&] {
                  readNrrd(corrupt, "");
              }).rfind("VolumeSource: '" + corrupt + "': corrupt gzip data (", 0),
              0u);
}
#else
TEST(NrrdReader, GzipNeedsZlib) {
    TempDir dir;
    const std::string path = dir.file("g.nrrd");
    writeText(
        path,
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\nendian: little\nencoding: gzip\n\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(path, ""); }),
              "VolumeSource: '" + path +
                  "': line 6: gzip encoding needs zlib, which this build of "
                  "Strata lacks (use raw or text)");
}
#endif

struct BadNrrd {
    const char* name;
    std::string text;
    std::string message;
};

TEST(NrrdReader, MalformedAndTruncatedFiles) {
    const std::string head = "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\n";
    const std::string raw = rawBytes<float>(1, false);
    const std::vector<BadNrrd> cases = {
        {"magic", "NRRD9\n", "line 1: not a NRRD file (it must start with NRRD0001 to NRRD0005)"},
        {"unknownField", "NRRD0004\ntype: float\ncolour: red\n\n",
         "line 3: unknown NRRD field 'colour'"},
        {"noColon", "NRRD0004\ntype float\n\n",
         "line 2: expected 'field: value', got 'type float'"},
        {"twice", "NRRD0004\ntype: float\ntype: float\n\n", "line 3: field 'type' given twice"},
        {"unknownType", "NRRD0004\ntype: flaot\n\n", "line 2: unknown type 'flaot'"},
        {"noType", "NRRD0004\ndimension: 3\n\n", "the header has no 'type' field"},
        {"noBlankLine", head + "encoding: raw",
         "the header does not end with a blank line, so there "
         "is no attached data (a detached header is named "
         ".nhdr and has 'data file')"},
        {"sizesMismatch", "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2\n\n",
         "line 4: sizes has 2 entries, dimension is 3"},
        {"badDimension", "NRRD0004\ntype: float\ndimension: 7\n\n",
         "line 3: dimension must be 1 to 4, got '7'"},
        {"noEncoding", head + "\n", "the header has no 'encoding' field"},
        {"noEndian", head + "encoding: raw\n\n" + raw,
         "the header has no 'endian' field (needed for float raw data)"},
        {"bzip2", head + "encoding: bzip2\n\n",
         "line 5: encoding 'bzip2' is not supported (raw, text, gzip)"},
        {"truncatedRaw", head + "endian: little\nencoding: raw\n\n" + raw.substr(0, 50),
         "the raw data holds 50 bytes, expected 96 (the file is truncated)"},
        {"truncatedText", head + "encoding: text\n\n1 2 3\n4 5\n",
         "line 8: the file ends after 5 of 24 values"},
        {"badText", head + "encoding: text\n\n1 2 3\n4 five\n",
         "line 8: expected a number, got 'five'"},
        {"badDirections", head + "space directions: (1,0,0) (0,1) (0,0,1)\nencoding: raw\n\n",
         "line 5: expected vectors of 3 numbers (space dimension 3), got '(0,1)'"},
        {"timeAxis",
         "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 2 4 5\nkinds: domain domain domain "
         "time\n\n",
         "line 5: time axes are not supported (one volume only)"},
        {"splitData", head + "encoding: raw\nendian: little\ndata file: LIST\n\n",
         "line 7: data split over several files is not supported"},
    };
    TempDir dir;
    for (const auto& bad : cases) {
        SCOPED_TRACE(bad.name);
        const std::string path = dir.file(std::string(bad.name) + ".nrrd");
        writeText(path, bad.text);
        EXPECT_EQ(errorMessage([&] { readNrrd(path, ""); }),
                  "VolumeSource: '" + path + "': " + bad.message);
    }
    writeText(dir.file("n.nhdr"), head + "encoding: raw\nendian: little\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(dir.file("n.nhdr"), ""); }),
              "VolumeSource: '" + dir.file("n.nhdr") +
                  "': a detached header (.nhdr) needs a 'data file' field");
    writeText(dir.file("m.nhdr"), head + "encoding: raw\nendian: little\ndata file: missing.raw\n");
    EXPECT_EQ(errorMessage([&] { readNrrd(dir.file("m.nhdr"), ""); }),
              "VolumeSource: '" + dir.file("m.nhdr") + "': line 7: cannot open the data file '" +
                  dir.file("missing.raw") + "'");
    writeText(dir.file("f.nrrd"), head + "endian: little\nencoding: raw\n\n" + raw);
    EXPECT_EQ(
        errorMessage([&] { readNrrd(dir.file("f.nrrd"), "density"); }),
        "VolumeSource: '" + dir.file("f.nrrd") + "': field 'density' not found (fields: values)");
}

}  // namespace
}  // namespace strata

// Pieces for data-parallel ranks (readNrrdPart): the header alone gives the grid without a
// voxel; a box's voxels read row by row are the whole volume's cropped, bit for bit, with the
// piece's place in the whole grid, for kept types in both byte orders, converted types,
// vector data and a detached header with byte skip -1. Text and gzip data cannot be read in
// part (null: the caller reads the whole file), nor a truncated file (the whole reader says
// why).
namespace strata {
namespace {

void expectPieceOfWhole(const std::string& path, const VoxelBox& box) {
    const auto whole = readNrrd(path, "");
    const auto grid = readNrrdPart(path, "", "VolumeSource", nullptr);
    ASSERT_TRUE(grid) << path;
    EXPECT_TRUE(grid->bytes.empty());
    EXPECT_EQ(grid->dimensions, whole->dimensions);
    EXPECT_EQ(grid->format, whole->format);
    EXPECT_EQ(grid->components, whole->components);
    EXPECT_EQ(grid->origin, whole->origin);
    const auto piece = readNrrdPart(path, "", "VolumeSource", &box);
    ASSERT_TRUE(piece) << path;
    const auto expected = whole->cropped(box);
    EXPECT_EQ(piece->dimensions, box.size());
    EXPECT_EQ(piece->bytes, expected->bytes) << path;
    EXPECT_EQ(piece->origin, expected->origin);
    ASSERT_TRUE(piece->piece);
    EXPECT_EQ(piece->piece->offset, box.lo);
    EXPECT_EQ(piece->piece->wholeDimensions, whole->dimensions);
    EXPECT_EQ(piece->valueRange, expected->valueRange);
    const Bounds a = piece->wholeWorldBounds(), b = whole->worldBounds();
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.min[k], b.min[k], 1e-12);
        EXPECT_NEAR(a.max[k], b.max[k], 1e-12);
    }
}

TEST(NrrdPieces, ABoxReadAloneIsTheWholeVolumeCropped) {
    TempDir dir;
    const VoxelBox box{{1, 0, 1}, {2, 1, 2}};
    const std::string f = dir.file("f.nrrd");
    writeText(f, "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\n" + kGeometry +
                     "endian: little\nencoding: raw\n\n" + rawBytes<float>(1, false));
    expectPieceOfWhole(f, box);
    const std::string u = dir.file("u.nrrd");
    writeText(u,
              "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 3 2 4\nendian: big\nencoding: "
              "raw\n\n" +
                  rawBytes<std::uint16_t>(1, true));
    expectPieceOfWhole(u, box);
    const std::string s = dir.file("s.nrrd");
    writeText(s,
              "NRRD0004\ntype: short\ndimension: 3\nsizes: 3 2 4\nendian: big\nencoding: "
              "raw\n\n" +
                  rawBytes<std::int16_t>(1, true));
    expectPieceOfWhole(s, box);
    const std::string v = dir.file("v.nrrd");
    writeText(v,
              "NRRD0004\ntype: float\ndimension: 4\nsizes: 2 3 2 4\nkinds: vector space "
              "space space\nendian: little\nencoding: raw\n\n" +
                  rawBytes<float>(2, false));
    expectPieceOfWhole(v, VoxelBox{{0, 1, 0}, {2, 1, 3}});
    writeText(dir.file("d.raw"), "junk" + rawBytes<float>(1, false));
    const std::string d = dir.file("d.nhdr");
    writeText(d,
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\nendian: little\nencoding: "
              "raw\nbyte skip: -1\ndata file: d.raw\n");
    expectPieceOfWhole(d, box);
}

TEST(NrrdPieces, DataThatCannotBeReadInPartIsLeftToTheWholeReader) {
    TempDir dir;
    const VoxelBox box{{0, 0, 0}, {1, 1, 1}};
    const std::string t = dir.file("t.nrrd");
    writeText(
        t, "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\nencoding: text\n\n" + textValues());
    EXPECT_FALSE(readNrrdPart(t, "", "VolumeSource", &box));
    EXPECT_FALSE(readNrrdPart(t, "", "VolumeSource", nullptr));
    const std::string cut = dir.file("cut.nrrd");
    writeText(cut,
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\nendian: little\nencoding: "
              "raw\n\n" +
                  rawBytes<float>(1, false).substr(0, 40));
    EXPECT_FALSE(readNrrdPart(cut, "", "VolumeSource", &box));
    EXPECT_NE(errorMessage([&] { readNrrd(cut, ""); }).find("truncated"), std::string::npos);
    // A box outside the grid is a caller's bug, refused with the grid's size.
    const std::string f = dir.file("f.nrrd");
    writeText(f,
              "NRRD0004\ntype: float\ndimension: 3\nsizes: 3 2 4\nendian: little\nencoding: "
              "raw\n\n" +
                  rawBytes<float>(1, false));
    const VoxelBox outside{{0, 0, 0}, {3, 1, 1}};
    EXPECT_NE(errorMessage([&] {
                  readNrrdPart(f, "", "VolumeSource", &outside);
              }).find("not a piece of a grid of 3x2x4"),
              std::string::npos);
}

}  // namespace
}  // namespace strata
