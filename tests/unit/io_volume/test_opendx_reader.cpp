// OpenDX reader: synthetic files whose every value is known (v = 100 i + 10 j + k, written with
// the last index fastest as the format prescribes), the real APBS-style potential in data/, and
// every malformed or truncated file with the exact message and line.

#include "io/opendx_reader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

#include "core/logging.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

constexpr int kNx = 3, kNy = 2, kNz = 4;

double valueAt(int i, int j, int k) {
    return 100.0 * i + 10.0 * j + k;
}

// Header lines 1-8 (the array line is 8), then the values three to a line from line 9 on.
std::string dxText(const std::string& arrayLine, int components = 1, int dropValues = 0,
                   const std::string& tail = "attribute \"dep\" string \"positions\"\n") {
    std::ostringstream s;
    s << "# written by the Strata tests\n"
      << "object 1 class gridpositions counts 3 2 4\n"
      << "origin 1.5 -2 0.25\n"
      << "delta 0.5 0 0\n"
      << "delta 0.25 1 0\n"
      << "delta 0 0 2\n"
      << "object 2 class gridconnections counts 3 2 4\n"
      << arrayLine << "\n";
    int written = 0;
    const int total = kNx * kNy * kNz * components - dropValues;
    for (int i = 0; i < kNx; ++i) {
        for (int j = 0; j < kNy; ++j) {
            for (int k = 0; k < kNz; ++k) {
                for (int c = 0; c < components; ++c) {
                    if (written == total)
                        break;
                    s << valueAt(i, j, k) + 1000.0 * c << ((written % 3 == 2) ? "\n" : " ");
                    ++written;
                }
            }
        }
    }
    if (written % 3 != 0)
        s << "\n";
    s << tail;
    return s.str();
}

const std::string kScalarArray = "object 3 class array type double rank 0 items 24 data follows";

TEST(OpenDxReader, ReadsValuesLastIndexFastestAndTheObliqueGrid) {
    TempDir dir;
    const std::string path = dir.file("grid.dx");
    writeText(path, dxText(kScalarArray) +
                        "object \"potential\" class field\n"
                        "component \"positions\" value 1\n"
                        "component \"connections\" value 2\n"
                        "component \"data\" value 3\n");
    const auto v = readOpenDx(path, "");
    ASSERT_EQ(v->dimensions, glm::ivec3(kNx, kNy, kNz));
    EXPECT_EQ(v->components, 1);
    EXPECT_EQ(v->format, VoxelFormat::Float32);
    EXPECT_EQ(v->fieldName, "3");
    for (int k = 0; k < kNz; ++k) {
        for (int j = 0; j < kNy; ++j) {
            for (int i = 0; i < kNx; ++i) {
                ASSERT_EQ(v->value(i, j, k), valueAt(i, j, k)) << i << "," << j << "," << k;
            }
        }
    }
    EXPECT_EQ(v->origin, glm::dvec3(1.5, -2.0, 0.25));
    // delta rows are the world steps of the three indices: index -> world maps (1, 1, 1) to
    // origin + d1 + d2 + d3.
    const glm::dvec4 corner = v->indexToWorld() * glm::dvec4(1, 1, 1, 1);
    EXPECT_NEAR(corner.x, 1.5 + 0.5 + 0.25, 1e-12);
    EXPECT_NEAR(corner.y, -2.0 + 1.0, 1e-12);
    EXPECT_NEAR(corner.z, 0.25 + 2.0, 1e-12);
    EXPECT_NEAR(v->spacing.y, std::sqrt(0.25 * 0.25 + 1.0), 1e-12);
    EXPECT_EQ(v->valueRange, glm::dvec2(0.0, valueAt(2, 1, 3)));
    EXPECT_EQ(v->nonFiniteCount, 0u);
}

TEST(OpenDxReader, ReadsVectorArrays) {
    TempDir dir;
    const std::string path = dir.file("vectors.dx");
    writeText(path,
              dxText("object 3 class array type float rank 1 shape 3 items 24 data follows", 3));
    const auto v = readOpenDx(path, "3");
    ASSERT_EQ(v->components, 3);
    EXPECT_EQ(v->value(2, 1, 3, 0), valueAt(2, 1, 3));
    EXPECT_EQ(v->value(2, 1, 3, 2), valueAt(2, 1, 3) + 2000.0);
    EXPECT_EQ(v->value(1, 0, 2, 1), valueAt(1, 0, 2) + 1000.0);
}

TEST(OpenDxReader, NonFiniteValuesAreKeptCountedAndWarnedOnce) {
    TempDir dir;
    const std::string path = dir.file("nan.dx");
    std::string text = dxText(kScalarArray);
    // Values 0, 1, 2 open line 9; replace two of them.
    text.replace(text.find("\n0 1 2\n"), 7, "\nnan 1 -inf\n");
    writeText(path, text);
    ScopedLogCapture log;
    const auto v = readOpenDx(path, "");
    EXPECT_EQ(v->nonFiniteCount, 2u);
    EXPECT_TRUE(std::isnan(v->value(0, 0, 0)));
    EXPECT_EQ(v->valueRange, glm::dvec2(1.0, valueAt(2, 1, 3)));
    ASSERT_EQ(log.count(LogLevel::Warn), 1);
    EXPECT_EQ(log.messages()[0].text,
              "'" + path + "': 2 voxels are NaN or Inf; they are treated as empty");
}

struct BadDx {
    const char* name;
    std::string text;
    std::string message;  // after "VolumeSource: '<path>': "
};

std::vector<BadDx> badFiles() {
    const std::string grid =
        "object 1 class gridpositions counts 3 2 4\norigin 0 0 0\n"
        "delta 1 0 0\ndelta 0 1 0\ndelta 0 0 1\n";
    return {
        {"noGrid", "object 3 class array type double rank 0 items 24 data follows\n",
         "line 1: the array comes before the gridpositions"},
        {"noGridAtAll", "# nothing\n",
         "no 'object ... class gridpositions counts nx ny nz' line "
         "(only regular grids are supported)"},
        {"badNumber",
         [] {
             std::string t = dxText(kScalarArray);
             t.replace(t.find("\n3 10 11\n"), 9, "\n3 abc 11\n");
             return t;
         }(),
         "line 10: expected a number, got 'abc'"},
        {"truncated", dxText(kScalarArray, 1, 4, ""),
         "line 15: the file ends after 20 of 24 values"},
        {"tooManyValues", dxText(kScalarArray, 1, 0, "7 8 9\n"),
         "line 17: more values than the 24 announced on line 8"},
        {"itemsMismatch", dxText("object 3 class array type double rank 0 items 20 data follows"),
         "line 8: items 20 does not match the 3x2x4 grid (24)"},
        {"binary",
         dxText("object 3 class array type double rank 0 items 24 lsb binary data follows"),
         "line 8: binary DX data is not supported (only text)"},
        {"dataFile", dxText("object 3 class array type double rank 0 items 24 data file x.bin"),
         "line 8: data in another file or at an offset is not supported (only 'data follows')"},
        {"rank2", dxText("object 3 class array type double rank 2 shape 3 items 24 data follows"),
         "line 8: rank 2 shape 3 is not supported (rank 0, or rank 1 with shape 1 to 4)"},
        {"twoCounts", "object 1 class gridpositions counts 3 2\n",
         "line 1: expected three counts (a 3D grid), got 2"},
        {"zeroCount", "object 1 class gridpositions counts 3 0 4\n", "line 1: invalid count '0'"},
        {"badOrigin", "object 1 class gridpositions counts 3 2 4\norigin 0 zero 0\n",
         "line 2: 'origin': expected a number, got 'zero'"},
        {"fourDeltas", grid + "delta 1 1 1\n",
         "line 6: a fourth 'delta' line (a 3D grid has three)"},
        {"twoDeltas",
         [] {
             std::string t = dxText(kScalarArray);
             t.erase(t.find("delta 0 0 2\n"), 12);
             return t;
         }(),
         "expected three 'delta' lines, found 2"},
        {"parallelDeltas",
         dxText(kScalarArray).replace(dxText(kScalarArray).find("delta 0 0 2"), 11, "delta 1 0 0"),
         "line 4: the grid axes are parallel (they span no volume)"},
        {"unknownLine", grid + "colour red\n",
         "line 6: unexpected 'colour' (expected object, origin, delta, attribute, component or "
         "end)"},
        {"unknownClass", "object 1 class productarray term 1\n",
         "line 1: unsupported object class 'productarray' (supported: gridpositions, "
         "gridconnections, array, field)"},
        {"connectionsDiffer", grid + "object 2 class gridconnections counts 3 2 5\n",
         "line 6: gridconnections counts differ from the gridpositions counts"},
    };
}

TEST(OpenDxReader, MalformedFilesNameTheLineAndTheProblem) {
    TempDir dir;
    for (const auto& bad : badFiles()) {
        SCOPED_TRACE(bad.name);
        const std::string path = dir.file(std::string(bad.name) + ".dx");
        writeText(path, bad.text);
        EXPECT_EQ(errorMessage([&] { readOpenDx(path, ""); }),
                  "VolumeSource: '" + path + "': " + bad.message);
    }
}

TEST(OpenDxReader, UnknownFieldListsTheArrays) {
    TempDir dir;
    const std::string path = dir.file("grid.dx");
    writeText(path, dxText(kScalarArray));
    EXPECT_EQ(errorMessage([&] { readOpenDx(path, "potential", "vol"); }),
              "vol: '" + path + "': field 'potential' not found (fields: 3)");
}

TEST(OpenDxReader, MissingFile) {
    EXPECT_EQ(errorMessage([] { readOpenDx("/nonexistent/a.dx", ""); }),
              "VolumeSource: '/nonexistent/a.dx': file not found");
}

// data/esp.dx: NGL's example electrostatic potential (MIT, see data/SOURCES.md). The figures
// are those data/SOURCES.md gives, recomputed from the text with a separate script.
TEST(OpenDxReader, RealPotential) {
    const std::string path = std::string(STRATA_PROJECT_DATA_DIR) + "/esp.dx";
    const auto v = readOpenDx(path, "");
    ASSERT_EQ(v->dimensions, glm::ivec3(57, 52, 26));
    EXPECT_EQ(v->origin, glm::dvec3(-4.24704, -6.5751, -3.33478));
    EXPECT_DOUBLE_EQ(v->spacing.x, 0.257037);
    EXPECT_DOUBLE_EQ(v->spacing.y, 0.255102);
    EXPECT_DOUBLE_EQ(v->spacing.z, 0.264782);
    EXPECT_EQ(v->orientation, glm::dmat3(1.0));
    EXPECT_EQ(v->valueRange, glm::dvec2(double(-0.088757f), double(19.5406f)));
    EXPECT_EQ(v->value(28, 26, 13), double(1.30561f));
    EXPECT_EQ(v->value(10, 20, 5), double(0.00258048f));
    int negative = 0, positive = 0;
    for (int k = 0; k < 26; ++k) {
        for (int j = 0; j < 52; ++j) {
            for (int i = 0; i < 57; ++i) {
                negative += v->value(i, j, k) < 0;
                positive += v->value(i, j, k) > 0;
            }
        }
    }
    EXPECT_EQ(negative, 25864);
    EXPECT_EQ(positive, 40136);
}

TEST(OpenDxReader, TruncatedRealFileIsAnError) {
    TempDir dir;
    const std::string path = dir.file("esp.dx");
    std::filesystem::copy_file(std::string(STRATA_PROJECT_DATA_DIR) + "/esp.dx", path);
    test::cutFileToHalf(path);
    const std::string message = errorMessage([&] { readOpenDx(path, ""); });
    EXPECT_NE(message.find("the file ends after "), std::string::npos) << message;
    EXPECT_NE(message.find(" of 77064 values"), std::string::npos) << message;
}

TEST(OpenDxReader, RealDensityFromSharedData) {
    const auto path = test::sharedFile("molecule/hf.dx");
    if (path.empty())
        GTEST_SKIP() << "../shared/data is not available";
    const auto v = readOpenDx(path.string(), "");
    EXPECT_EQ(v->dimensions, glm::ivec3(57, 52, 26));
    EXPECT_EQ(v->valueRange.x, 0.0);
    EXPECT_NEAR(v->valueRange.y, 12.68, 0.01);
}

}  // namespace
}  // namespace strata
