// Gaussian cube reader: synthetic files in bohr and in angstrom, orbital cubes with several
// orbitals, the real orbital and oblique density cubes from ../shared/data (skipped when
// absent), and malformed files with the exact message and line.

#include "io/cube_reader.h"

#include <gtest/gtest.h>

#include <sstream>

#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

constexpr int kN1 = 3, kN2 = 2, kN3 = 4;

double valueAt(int i, int j, int k, int orbital = 0) {
    return 100.0 * i + 10.0 * j + k + 1000.0 * orbital;
}

struct CubeSpec {
    int sign = 1;               // +1: bohr, -1: angstrom
    std::vector<int> orbitals;  // empty: a density cube
    int dropValues = 0;
    std::string tail;
};

// Lines: 1-2 comments, 3 atoms and origin, 4-6 axes, 7-8 two atoms, [9: orbitals], values in
// rows of at most six per (i, j), as Gaussian writes them.
std::string cubeText(const CubeSpec& spec) {
    std::ostringstream s;
    const int atoms = spec.orbitals.empty() ? 2 : -2;
    s << " written by the Strata tests\n second comment line\n";
    s << atoms << " 1.0 -2.0 0.5\n";
    s << spec.sign * kN1 << " 0.5 0.0 0.0\n";
    s << spec.sign * kN2 << " 0.25 1.0 0.0\n";
    s << spec.sign * kN3 << " 0.0 0.0 2.0\n";
    s << "6 6.0 0.0 0.0 0.0\n1 1.0 1.0 0.0 0.0\n";
    if (!spec.orbitals.empty()) {
        s << spec.orbitals.size();
        for (int mo : spec.orbitals)
            s << " " << mo;
        s << "\n";
    }
    const int perPoint = spec.orbitals.empty() ? 1 : static_cast<int>(spec.orbitals.size());
    int remaining = kN1 * kN2 * kN3 * perPoint - spec.dropValues;
    for (int i = 0; i < kN1; ++i) {
        for (int j = 0; j < kN2; ++j) {
            int inRow = 0;
            for (int k = 0; k < kN3; ++k) {
                for (int m = 0; m < perPoint && remaining > 0; ++m, --remaining) {
                    s << " " << valueAt(i, j, k, m);
                    if (++inRow % 6 == 0)
                        s << "\n";
                }
            }
            if (inRow % 6 != 0)
                s << "\n";
        }
    }
    s << spec.tail;
    return s.str();
}

void expectValues(const Volume& v, int orbital) {
    for (int k = 0; k < kN3; ++k) {
        for (int j = 0; j < kN2; ++j) {
            for (int i = 0; i < kN1; ++i) {
                ASSERT_EQ(v.value(i, j, k), valueAt(i, j, k, orbital)) << i << "," << j << "," << k;
            }
        }
    }
}

TEST(CubeReader, BohrUnitsBecomeAngstromAndAxisThreeRunsFastest) {
    TempDir dir;
    const std::string path = dir.file("density.cube");
    writeText(path, cubeText({}));
    const auto v = readCube(path, "");
    ASSERT_EQ(v->dimensions, glm::ivec3(kN1, kN2, kN3));
    EXPECT_EQ(v->fieldName, "values");
    expectValues(*v, 0);
    const double b = kBohrInAngstrom;
    EXPECT_NEAR(v->origin.x, 1.0 * b, 1e-15);
    EXPECT_NEAR(v->origin.y, -2.0 * b, 1e-15);
    EXPECT_NEAR(v->origin.z, 0.5 * b, 1e-15);
    const glm::dvec4 corner = v->indexToWorld() * glm::dvec4(1, 1, 1, 1);
    EXPECT_NEAR(corner.x, (1.0 + 0.5 + 0.25) * b, 1e-14);
    EXPECT_NEAR(corner.y, (-2.0 + 1.0) * b, 1e-14);
    EXPECT_NEAR(corner.z, (0.5 + 2.0) * b, 1e-14);
}

TEST(CubeReader, NegativeCountsMeanAngstrom) {
    TempDir dir;
    const std::string path = dir.file("angstrom.cube");
    CubeSpec spec;
    spec.sign = -1;
    writeText(path, cubeText(spec));
    const auto v = readCube(path, "");
    ASSERT_EQ(v->dimensions, glm::ivec3(kN1, kN2, kN3));
    EXPECT_EQ(v->origin, glm::dvec3(1.0, -2.0, 0.5));
    EXPECT_DOUBLE_EQ(v->spacing.z, 2.0);
    expectValues(*v, 0);
}

TEST(CubeReader, OrbitalCubesHaveAFieldPerOrbital) {
    TempDir dir;
    const std::string path = dir.file("orbitals.cube");
    CubeSpec spec;
    spec.orbitals = {5, 7};
    writeText(path, cubeText(spec));
    const auto first = readCube(path, "");
    EXPECT_EQ(first->fieldName, "mo5");
    expectValues(*first, 0);
    const auto second = readCube(path, "mo7");
    EXPECT_EQ(second->fieldName, "mo7");
    expectValues(*second, 1);
    EXPECT_EQ(errorMessage([&] { readCube(path, "mo6"); }),
              "VolumeSource: '" + path + "': field 'mo6' not found (fields: mo5, mo7)");
}

struct BadCube {
    const char* name;
    std::string text;
    std::string message;
};

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
}

TEST(CubeReader, MalformedFilesNameTheLineAndTheProblem) {
    const std::string good = cubeText({});
    CubeSpec truncated;
    truncated.dropValues = 5;
    CubeSpec extra;
    extra.tail = " 1.0\n";
    CubeSpec orbital;
    orbital.orbitals = {3};
    const std::vector<BadCube> cases = {
        {"empty", "", "line 1: the file ends in the two comment lines"},
        {"noGrid", " a\n b\n",
         "line 3: the file ends in the header (expected 'atoms x y z [values "
         "per point]')"},
        {"badAxis", replaced(good, "2 0.25 1.0 0.0", "2 0.25 1.0"),
         "line 5: expected 'n x y z (grid points and axis step)'"},
        {"wordInAxis", replaced(good, "2 0.25 1.0 0.0", "2 0.25 one 0.0"),
         "line 5: expected 'n x y z (grid points and axis step)', got 'one'"},
        {"zeroPoints", replaced(good, "3 0.5 0.0 0.0", "0 0.5 0.0 0.0"),
         "line 4: invalid grid point count 0"},
        {"fractionalAtoms", replaced(good, "2 1.0 -2.0 0.5", "2.5 1.0 -2.0 0.5"),
         "line 3: the atom count must be a whole number"},
        {"shortAtom", replaced(good, "1 1.0 1.0 0.0 0.0", "1 1.0 1.0 0.0"),
         "line 8: expected 'Z charge x y z (atom 2)'"},
        {"zeroAxis", replaced(good, "4 0.0 0.0 2.0", "4 0.0 0.0 0.0"),
         "line 6: grid axis 3 has no length"},
        {"truncated", cubeText(truncated), "line 13: the file ends after 19 of 24 values"},
        {"extraValue", cubeText(extra),
         "line 15: more values than the 3x2x4 grid holds (next: '1.0')"},
        {"badValue", replaced(good, " 210 211", " 210 2x1"),
         "line 14: expected a number, got '2x1'"},
        {"noOrbitalCount", replaced(cubeText(orbital), "1 3\n", "x 3\n"),
         "line 9: expected the orbital count (the atom count is negative, so this is an orbital "
         "cube)"},
    };
    TempDir dir;
    for (const auto& bad : cases) {
        SCOPED_TRACE(bad.name);
        const std::string path = dir.file(std::string(bad.name) + ".cube");
        writeText(path, bad.text);
        EXPECT_EQ(errorMessage([&] { readCube(path, ""); }),
                  "VolumeSource: '" + path + "': " + bad.message);
    }
}

// The real files; their figures are the ones ../shared/data/SOURCES.md gives, recomputed from
// the text by a separate script.
TEST(CubeReader, RealOrbital) {
    const auto path = test::sharedFile("molecule/benzene-homo.cube");
    if (path.empty())
        GTEST_SKIP() << "../shared/data is not available";
    const auto v = readCube(path.string(), "");
    ASSERT_EQ(v->dimensions, glm::ivec3(55, 55, 40));
    EXPECT_EQ(v->fieldName, "mo21");
    EXPECT_DOUBLE_EQ(v->spacing.x, 0.333333 * kBohrInAngstrom);
    EXPECT_NEAR(v->origin.x, -9.021977 * kBohrInAngstrom, 1e-12);
    EXPECT_EQ(v->valueRange, glm::dvec2(double(-0.21246f), double(0.212535f)));
    EXPECT_EQ(v->value(27, 27, 20), double(-0.00069608f));
    EXPECT_EQ(v->value(3, 5, 7), double(2.31144e-08f));
    std::size_t negative = 0;
    for (int k = 0; k < 40; ++k)
        for (int j = 0; j < 55; ++j)
            for (int i = 0; i < 55; ++i)
                negative += v->value(i, j, k) < 0;
    EXPECT_EQ(negative, 60500u);
}

TEST(CubeReader, RealObliqueDensity) {
    const auto path = test::sharedFile("molecule/m4_TotalDensity.cube");
    if (path.empty())
        GTEST_SKIP() << "../shared/data is not available";
    const auto v = readCube(path.string(), "");
    ASSERT_EQ(v->dimensions, glm::ivec3(25, 22, 31));
    const glm::dvec3 a1(0.184713, 0.433239, -0.315565), a2(0.146492, 0.280263, 0.470519),
        a3(0.515574, -0.234848, -0.020634);
    const glm::dmat3 m =
        v->orientation * glm::dmat3(glm::dvec3(v->spacing.x, 0, 0), glm::dvec3(0, v->spacing.y, 0),
                                    glm::dvec3(0, 0, v->spacing.z));
    for (int c = 0; c < 3; ++c) {
        const glm::dvec3 expected = (c == 0 ? a1 : c == 1 ? a2 : a3) * kBohrInAngstrom;
        for (int r = 0; r < 3; ++r)
            EXPECT_NEAR(m[c][r], expected[r], 1e-12) << c << "," << r;
    }
    EXPECT_NEAR(v->origin.y, -4.616844 * kBohrInAngstrom, 1e-12);
    EXPECT_EQ(v->valueRange.y, double(0.492792f));
    EXPECT_EQ(v->value(12, 11, 15), double(0.271949f));
}

}  // namespace
}  // namespace strata
