#include "io/vtk_mesh_reader.h"

#include <gtest/gtest.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkFloatArray.h>
#include <vtkHexahedron.h>
#include <vtkNew.h>
#include <vtkPLYWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataWriter.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkTriangleFilter.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>

#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;

// An axis-aligned box, deliberately off-centre and not a cube, so that bounds catch swapped
// axes: 8 shared corners, 6 quads wound counter-clockwise seen from outside.
const glm::dvec3 kMin(-1.0, 0.0, 2.0);
const glm::dvec3 kMax(1.0, 3.0, 2.5);
const glm::dvec3 kCenter = (kMin + kMax) * 0.5;

glm::dvec3 corner(int n) {
    return glm::dvec3(n & 1 ? kMax.x : kMin.x, n & 2 ? kMax.y : kMin.y, n & 4 ? kMax.z : kMin.z);
}

const int kQuads[6][4] = {
    {0, 2, 3, 1},  // z = min, normal -z
    {4, 5, 7, 6},  // z = max, +z
    {0, 1, 5, 4},  // y = min, -y
    {2, 6, 7, 3},  // y = max, +y
    {0, 4, 6, 2},  // x = min, -x
    {1, 3, 7, 5},  // x = max, +x
};

// "temperature" at a corner, so a test can check that scalars stay with their vertex.
float temperatureAt(const glm::dvec3& p) {
    return static_cast<float>(p.x + 10.0 * p.y + 100.0 * p.z);
}

vtkSmartPointer<vtkPolyData> makeBox(bool withScalars = false) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    for (int n = 0; n < 8; ++n) {
        points->InsertNextPoint(corner(n).x, corner(n).y, corner(n).z);
    }
    poly->SetPoints(points);
    vtkNew<vtkCellArray> quads;
    for (const auto& q : kQuads) {
        const vtkIdType ids[4] = {q[0], q[1], q[2], q[3]};
        quads->InsertNextCell(4, ids);
    }
    poly->SetPolys(quads);
    if (withScalars) {
        vtkNew<vtkFloatArray> t;
        t->SetName("temperature");
        for (int n = 0; n < 8; ++n) {
            t->InsertNextValue(temperatureAt(corner(n)));
        }
        poly->GetPointData()->AddArray(t);
    }
    return poly;
}

// A wavy n x n grid of quads: large enough that cutting its file in half cuts the data, not
// the header.
vtkSmartPointer<vtkPolyData> makeSheet(int n) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            points->InsertNextPoint(i, j, std::sin(0.3 * i) * std::cos(0.2 * j));
        }
    }
    poly->SetPoints(points);
    vtkNew<vtkCellArray> quads;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const vtkIdType a = j * (n + 1) + i;
            const vtkIdType ids[4] = {a, a + 1, a + n + 2, a + n + 1};
            quads->InsertNextCell(4, ids);
        }
    }
    poly->SetPolys(quads);
    return poly;
}

vtkSmartPointer<vtkPolyData> triangulated(vtkPolyData* poly) {
    vtkNew<vtkTriangleFilter> filter;
    filter->SetInputData(poly);
    filter->Update();
    return filter->GetOutput();
}

std::string boxObj() {
    std::ostringstream out;
    out << "# box\no box\n";
    for (int n = 0; n < 8; ++n) {
        out << "v " << corner(n).x << " " << corner(n).y << " " << corner(n).z << "\n";
    }
    out << "vt 0 0\n";
    for (const auto& q : kQuads) {
        out << "f " << q[0] + 1 << "/1 " << q[1] + 1 << "/1 " << q[2] + 1 << " " << q[3] + 1
            << "\n";
    }
    return out.str();
}

void expectClosedBox(const Mesh& mesh) {
    ASSERT_EQ(mesh.triangles.size(), 12u);
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    const Bounds b = mesh.bounds();
    EXPECT_EQ(b.min, kMin);
    EXPECT_EQ(b.max, kMax);
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        EXPECT_NEAR(glm::length(mesh.normals[i]), 1.0f, 1e-6f) << "vertex " << i;
        EXPECT_GT(glm::dot(glm::dvec3(mesh.normals[i]), glm::dvec3(mesh.positions[i]) - kCenter),
                  0.0)
            << "vertex " << i << " normal points inward";
    }
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.x]), b2(mesh.positions[t.y]), c(mesh.positions[t.z]);
        const glm::dvec3 faceNormal = glm::cross(b2 - a, c - a);
        EXPECT_GT(glm::dot(faceNormal, (a + b2 + c) / 3.0 - kCenter), 0.0)
            << "triangle wound inward";
    }
}

struct MeshCase {
    const char* name;
    const char* file;
    std::function<void(const std::string&)> write;
    std::size_t vertices;
};

class MeshFormats : public ::testing::TestWithParam<MeshCase> {};

// Every format holds the box as quads (STL: triangles) without normals; the reader triangulates,
// computes normals without splitting (so the vertex count is the file's) and keeps them outward.
TEST_P(MeshFormats, BoxWithComputedNormals) {
    TempDir dir;
    const std::string path = dir.file(GetParam().file);
    GetParam().write(path);
    const auto mesh = readVtkMesh(path);
    expectClosedBox(*mesh);
    EXPECT_EQ(mesh->positions.size(), GetParam().vertices);
    EXPECT_TRUE(mesh->scalars.empty());
    EXPECT_TRUE(mesh->colors.empty());
}

void writeStl(const std::string& path, bool binary) {
    vtkNew<vtkSTLWriter> writer;
    writer->SetInputData(triangulated(makeBox()));
    writer->SetFileName(path.c_str());
    if (binary) {
        writer->SetFileTypeToBinary();
    } else {
        writer->SetFileTypeToASCII();
    }
    writer->Write();
}

void writePly(const std::string& path, bool binary, vtkPolyData* poly = nullptr) {
    vtkNew<vtkPLYWriter> writer;
    writer->SetInputData(poly ? poly : makeBox().GetPointer());
    writer->SetFileName(path.c_str());
    if (binary) {
        writer->SetFileTypeToBinary();
    } else {
        writer->SetFileTypeToASCII();
    }
    writer->Write();
}

void writeVtp(const std::string& path, vtkPolyData* poly) {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(poly);
    writer->SetFileName(path.c_str());
    writer->Write();
}

void writeLegacyPoly(const std::string& path, vtkPolyData* poly) {
    vtkNew<vtkPolyDataWriter> writer;
    writer->SetInputData(poly);
    writer->SetFileName(path.c_str());
    writer->SetFileTypeToBinary();
    writer->Write();
}

INSTANTIATE_TEST_SUITE_P(
    Io, MeshFormats,
    ::testing::Values(
        MeshCase{"StlBinary", "box.stl", [](const std::string& p) { writeStl(p, true); }, 8},
        MeshCase{"StlAscii", "box.stl", [](const std::string& p) { writeStl(p, false); }, 8},
        MeshCase{"PlyBinary", "box.ply", [](const std::string& p) { writePly(p, true); }, 8},
        MeshCase{"PlyAscii", "box.ply", [](const std::string& p) { writePly(p, false); }, 8},
        MeshCase{"Vtp", "box.vtp", [](const std::string& p) { writeVtp(p, makeBox()); }, 8},
        MeshCase{"LegacyPolyData", "box.vtk",
                 [](const std::string& p) { writeLegacyPoly(p, makeBox()); }, 8},
        MeshCase{"Obj", "box.obj", [](const std::string& p) { test::writeText(p, boxObj()); }, 8},
        MeshCase{"LegacyUnstructuredHexahedron", "hex.vtk",
                 [](const std::string& p) {
                     vtkNew<vtkUnstructuredGrid> grid;
                     vtkNew<vtkPoints> points;
                     // VTK's hexahedron numbers the bottom face counter-clockwise, then the top.
                     for (int n : {0, 1, 3, 2, 4, 5, 7, 6}) {
                         points->InsertNextPoint(corner(n).x, corner(n).y, corner(n).z);
                     }
                     grid->SetPoints(points);
                     vtkNew<vtkHexahedron> hex;
                     for (int n = 0; n < 8; ++n) {
                         hex->GetPointIds()->SetId(n, n);
                     }
                     grid->InsertNextCell(hex->GetCellType(), hex->GetPointIds());
                     vtkNew<vtkUnstructuredGridWriter> writer;
                     writer->SetInputData(grid);
                     writer->SetFileName(p.c_str());
                     writer->Write();
                 },
                 8}),
    [](const auto& row) { return std::string(row.param.name); });

TEST(VtkMeshReader, FileNormalsAreKeptAndNormalised) {
    TempDir dir;
    auto box = makeBox();
    vtkNew<vtkFloatArray> normals;
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    // Not unit length, and wrong for most of the box: the reader must keep them anyway.
    for (int n = 0; n < 8; ++n) {
        normals->InsertNextTuple3(0.0, 0.0, 2.0);
    }
    box->GetPointData()->SetNormals(normals);
    writeVtp(dir.file("normals.vtp"), box);
    const auto mesh = readVtkMesh(dir.file("normals.vtp"));
    ASSERT_EQ(mesh->normals.size(), 8u);
    for (const auto& n : mesh->normals) {
        EXPECT_EQ(n, glm::vec3(0, 0, 1));
    }
}

TEST(VtkMeshReader, ObjCornerNormalsSplitVertices) {
    TempDir dir;
    // Two triangles of one quad with per-corner normals; negative indices count back.
    test::writeText(dir.file("quad.obj"),
                    "v 0 0 0\nv +1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 3\n"
                    "f 1//1 2//1 3//1\nf -4//-1 -2//-1 -1//-1\n");
    const auto mesh = readVtkMesh(dir.file("quad.obj"));
    EXPECT_EQ(mesh->triangles.size(), 2u);
    // (1, n1) (2, n1) (3, n1) (1, n2) (3, n2) (4, n2): vertices 1 and 3 appear with two normals.
    EXPECT_EQ(mesh->positions.size(), 6u);
    for (const auto& n : mesh->normals) {
        EXPECT_EQ(n, glm::vec3(0, 0, 1));
    }
}

TEST(VtkMeshReader, ScalarFieldStaysWithItsVertex) {
    TempDir dir;
    const std::string path = dir.file("hot.vtp");
    writeVtp(path, makeBox(true));
    const auto mesh = readVtkMesh(path, "temperature");
    expectClosedBox(*mesh);
    ASSERT_EQ(mesh->scalars.size(), mesh->positions.size());
    for (std::size_t i = 0; i < mesh->positions.size(); ++i) {
        EXPECT_EQ(mesh->scalars[i], temperatureAt(glm::dvec3(mesh->positions[i])));
    }
    EXPECT_TRUE(readVtkMesh(path)->scalars.empty());

    // A vector field colours by its magnitude; cell data cannot become vertex scalars.
    auto box = makeBox(true);
    vtkNew<vtkFloatArray> flow;
    flow->SetName("flow");
    flow->SetNumberOfComponents(3);
    for (int n = 0; n < 8; ++n) {
        flow->InsertNextTuple3(3.0, 0.0, 4.0 * n);
    }
    box->GetPointData()->AddArray(flow);
    vtkNew<vtkFloatArray> region;
    region->SetName("region");
    for (int n = 0; n < 6; ++n) {
        region->InsertNextValue(static_cast<float>(n));
    }
    box->GetCellData()->AddArray(region);
    const std::string both = dir.file("both.vtp");
    writeVtp(both, box);
    const auto speed = readVtkMesh(both, "flow");
    ASSERT_EQ(speed->scalars.size(), 8u);
    EXPECT_EQ(*std::min_element(speed->scalars.begin(), speed->scalars.end()), 3.0f);
    EXPECT_FLOAT_EQ(*std::max_element(speed->scalars.begin(), speed->scalars.end()),
                    std::sqrt(793.0f));
    EXPECT_EQ(errorMessage([&] { readVtkMesh(both, "region"); }),
              "MeshSource: '" + both +
                  "': field 'region' is cell data; vertex scalars need point data (fields: "
                  "temperature, flow)");
    EXPECT_EQ(errorMessage([&] { readVtkMesh(path, "speed"); }),
              "MeshSource: '" + path + "': field 'speed' not found (fields: temperature)");
}

TEST(VtkMeshReader, VertexColoursBecomeLinear) {
    TempDir dir;
    auto box = makeBox();
    vtkNew<vtkUnsignedCharArray> rgb;
    rgb->SetName("RGB");
    rgb->SetNumberOfComponents(3);
    for (int n = 0; n < 8; ++n) {
        rgb->InsertNextTuple3(255, 128, 0);
    }
    box->GetPointData()->SetScalars(rgb);
    const std::string path = dir.file("colour.ply");
    vtkNew<vtkPLYWriter> writer;
    writer->SetInputData(box);
    writer->SetFileName(path.c_str());
    writer->SetArrayName("RGB");
    writer->Write();
    const auto mesh = readVtkMesh(path);
    ASSERT_EQ(mesh->colors.size(), mesh->positions.size());
    for (const auto& c : mesh->colors) {
        EXPECT_FLOAT_EQ(c.r, 1.0f);
        EXPECT_NEAR(c.g, 0.2158605f, 1e-6f);  // sRGB 128/255 in linear light
        EXPECT_EQ(c.b, 0.0f);
        EXPECT_EQ(c.a, 1.0f);
    }
}

// A PLY with what files in the wild carry: a UTF-8 comment, normals, colours with alpha, a
// scalar property, a quad, an element Strata does not use (with a list), double positions.
// The same mesh in ASCII and in both byte orders must read the same.
std::string plyFile(const std::string& format) {
    std::string header = "ply\nformat " + format +
                         " 1.0\ncomment Gemessen in Zürich\nelement vertex 4\n"
                         "property double x\nproperty double y\nproperty double z\n"
                         "property float nx\nproperty float ny\nproperty float nz\n"
                         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                         "property uchar alpha\nproperty float quality\n"
                         "element edge 1\nproperty list uchar int vertex_pair\n"
                         "element face 1\nproperty list uchar uint vertex_indices\n"
                         "end_header\n";
    const double xyz[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    const unsigned char rgba[4][4] = {
        {255, 0, 0, 255}, {0, 255, 0, 128}, {0, 0, 255, 0}, {255, 255, 255, 255}};
    if (format == "ascii") {
        std::ostringstream body;
        for (int v = 0; v < 4; ++v) {
            body << xyz[v][0] << ' ' << xyz[v][1] << ' ' << xyz[v][2] << " 0 0 1";
            for (int c = 0; c < 4; ++c) {
                body << ' ' << int(rgba[v][c]);
            }
            body << ' ' << 0.5 * v << "\n";
        }
        body << "\n2 0 2\n4\t0 1 2 3\r\n";
        return header + body.str();
    }
    const bool big = format == "binary_big_endian";
    std::string body;
    auto put = [&](const void* value, std::size_t size) {
        std::string bytes(static_cast<const char*>(value), size);
        if (big) {
            std::reverse(bytes.begin(), bytes.end());  // the test machine is little-endian
        }
        body += bytes;
    };
    for (int v = 0; v < 4; ++v) {
        for (double c : xyz[v]) {
            put(&c, 8);
        }
        for (float n : {0.0f, 0.0f, 1.0f}) {
            put(&n, 4);
        }
        put(rgba[v], 1), put(rgba[v] + 1, 1), put(rgba[v] + 2, 1), put(rgba[v] + 3, 1);
        const float quality = 0.5f * static_cast<float>(v);
        put(&quality, 4);
    }
    const unsigned char two = 2, four = 4;
    put(&two, 1);
    for (std::int32_t i : {0, 2}) {
        put(&i, 4);
    }
    put(&four, 1);
    for (std::uint32_t i : {0u, 1u, 2u, 3u}) {
        put(&i, 4);
    }
    return header + body;
}

TEST(VtkMeshReader, PlyInEveryEncoding) {
    TempDir dir;
    for (const std::string format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        SCOPED_TRACE(format);
        const std::string path = dir.file(format + ".ply");
        test::writeText(path, plyFile(format));
        const auto mesh = readVtkMesh(path, "quality");
        ASSERT_EQ(mesh->positions.size(), 4u);
        ASSERT_EQ(mesh->triangles.size(), 2u);  // the quad
        EXPECT_EQ(mesh->positions[2], glm::vec3(2, 1, 0));
        for (const auto& n : mesh->normals) {
            EXPECT_EQ(n, glm::vec3(0, 0, 1));
        }
        ASSERT_EQ(mesh->colors.size(), 4u);
        EXPECT_EQ(mesh->colors[0], glm::vec4(1, 0, 0, 1));
        EXPECT_EQ(mesh->colors[1], glm::vec4(0, 1, 0, 128.0f / 255.0f));
        EXPECT_EQ(mesh->colors[2], glm::vec4(0, 0, 1, 0));
        ASSERT_EQ(mesh->scalars.size(), 4u);
        EXPECT_EQ(mesh->scalars[3], 1.5f);
        std::set<unsigned> used;
        for (const auto& t : mesh->triangles) {
            used.insert({t.x, t.y, t.z});
        }
        EXPECT_EQ(used, (std::set<unsigned>{0, 1, 2, 3}));
    }
}

TEST(VtkMeshReader, PlyValuesThatAreWrong) {
    TempDir dir;
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const struct {
        std::string body, problem;
    } cases[] = {
        {"0 0 0\n1 0 zero\n0 1 0\n3 0 1 2\n", "'vertex' element 2: 'z' is 'zero', not a number"},
        {"0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "'vertex' element 2: 'y' is nan"},
        {"0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "'vertex' element 2: its line ends before 'z'"},
        {"0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
         "'face' element 1: its line ends before value 3 of 'vertex_indices'"},
        {"0 0 0\n1 0 0\n0 1 0\n2.5 0 1\n", "'face' element 1: invalid list length 2.5"},
        {"0 0 0\n1 0 0\n0 1 0\n", "expected 1 'face' element, the file ends in element 1"},
    };
    int n = 0;
    for (const auto& c : cases) {
        const std::string path = dir.file("bad" + std::to_string(n++) + ".ply");
        test::writeText(path, head + c.body);
        EXPECT_EQ(errorMessage([&] { readVtkMesh(path); }),
                  "MeshSource: '" + path + "': cannot read: " + c.problem);
    }
    // Headers Strata's reader refuses rather than guess which one is meant.
    const struct {
        std::string header, problem;
    } headers[] = {
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement vertex 1\n"
         "end_header\n",
         "PLY header: a second 'vertex' element"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\n"
         "end_header\n",
         "PLY header: element 'vertex' has two properties 'x'"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x y\nend_header\n",
         "PLY header: malformed line 'property float x y'"},
    };
    for (const auto& c : headers) {
        const std::string path = dir.file("header" + std::to_string(n++) + ".ply");
        test::writeText(path, c.header + "0\n");
        EXPECT_EQ(errorMessage([&] { readVtkMesh(path); }),
                  "MeshSource: '" + path + "': cannot read: " + c.problem);
    }
}

TEST(VtkMeshReader, MissingFileAndUnsupportedExtension) {
    TempDir dir;
    const std::string missing = dir.file("x.stl");
    EXPECT_EQ(errorMessage([&] { readVtkMesh(missing); }),
              "MeshSource: '" + missing + "': file not found");
    const std::string off = dir.file("x.off");
    test::writeText(off, "OFF\n");
    EXPECT_EQ(errorMessage([&] { readVtkMesh(off); }),
              "MeshSource: '" + off +
                  "': unsupported file type '.off' (supported: .vtp, .vtk, .stl, .ply, .obj, "
                  ".vtu, .pvtu, .vtr, .pvtr, .vts, .pvts, .pvti, .pvtp, .vtm, .pvd)");
}

class QuietMeshFailure : public ::testing::Test {
protected:
    std::string failWith(const std::string& path, const std::string& field = "") {
        ::testing::internal::CaptureStderr();
        ::testing::internal::CaptureStdout();
        std::string message = errorMessage([&] { readVtkMesh(path, field); });
        EXPECT_EQ(::testing::internal::GetCapturedStdout(), "");
        EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
        return message;
    }
    std::string prefix(const std::string& path) const { return "MeshSource: '" + path + "': "; }
    TempDir dir_;
};

TEST_F(QuietMeshFailure, TruncatedBinaryStl) {
    const std::string path = dir_.file("cut.stl");
    writeStl(path, true);
    test::cutFileToHalf(path);  // 84 + 12 * 50 = 684 bytes
    EXPECT_EQ(failWith(path), prefix(path) +
                                  "cannot read: binary STL with 12 triangles needs 684 bytes, "
                                  "the file has 342: the file ends early");
}

TEST_F(QuietMeshFailure, TruncatedPly) {
    // VTK 9.1's PLY reader aborted the process on these; Strata's must name where they end.
    for (bool binary : {true, false}) {
        const std::string path = dir_.file(binary ? "cut.ply" : "cut_ascii.ply");
        writePly(path, binary, makeSheet(20));
        test::cutFileToHalf(path);
        const std::string message = failWith(path);
        EXPECT_EQ(message.rfind(prefix(path) + "cannot read: expected ", 0), 0u) << message;
        EXPECT_NE(message.find("the file ends in element"), std::string::npos) << message;
    }
}

TEST_F(QuietMeshFailure, TruncatedVtpAndLegacy) {
    const std::string vtp = dir_.file("cut.vtp");
    writeVtp(vtp, makeBox(true));
    test::cutFileToHalf(vtp);
    const std::string vtpMessage = failWith(vtp);
    EXPECT_EQ(vtpMessage.rfind(prefix(vtp) + "cannot read: ", 0), 0u) << vtpMessage;

    const std::string vtk = dir_.file("cut.vtk");
    writeLegacyPoly(vtk, makeSheet(20));
    test::cutFileToHalf(vtk);
    // 441 points (5292 bytes), 401 offsets (3208 bytes), then 1600 point ids: half the file
    // ends inside the ids. The check before VTK (legacy_vtk_check.h) names them and their size.
    EXPECT_EQ(failWith(vtk), prefix(vtk) +
                                 "cannot read: expected 1600 point ids of POLYGONS (12800 bytes), "
                                 "the file ends early (2077 bytes left)");

    // Cut inside the polygons of the box, the check names the block it was reading.
    writeLegacyPoly(vtk, makeBox());
    test::cutFileToHalf(vtk);
    const std::string legacyMessage = failWith(vtk);
    EXPECT_EQ(legacyMessage.rfind(prefix(vtk) + "cannot read: expected ", 0), 0u) << legacyMessage;
    EXPECT_NE(legacyMessage.find("POLYGONS"), std::string::npos) << legacyMessage;

    const std::string header = dir_.file("header.ply");
    writePly(header, true);
    std::filesystem::resize_file(header, 40);
    EXPECT_EQ(failWith(header),
              prefix(header) + "cannot read: the file ends inside the PLY header");
}

TEST_F(QuietMeshFailure, CorruptIndices) {
    const std::string obj = dir_.file("bad.obj");
    test::writeText(obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n");
    EXPECT_EQ(failWith(obj),
              prefix(obj) + "cannot read: line 5: face refers to vertex 9, but the file has 3");
    const std::string ply = dir_.file("bad.ply");
    test::writeText(
        ply,
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
    EXPECT_EQ(failWith(ply), prefix(ply) + "cannot read: face 1 refers to vertex 7 of 3");
}

TEST_F(QuietMeshFailure, GarbageFiles) {
    const std::string garbage = "garbage garbage\n\x01\x02 lorem ipsum dolor sit amet\n";
    const std::string vtp = dir_.file("g.vtp");
    test::writeText(vtp, garbage);
    EXPECT_EQ(
        failWith(vtp),
        prefix(vtp) + "cannot read: not a VTK XML polydata file (<VTKFile type=\"PolyData\">)");
    const std::string ply = dir_.file("g.ply");
    test::writeText(ply, garbage);
    EXPECT_EQ(failWith(ply),
              prefix(ply) + "cannot read: not a PLY file (it must start with 'ply')");
    const std::string stl = dir_.file("g.stl");
    test::writeText(stl, garbage);
    EXPECT_EQ(failWith(stl), prefix(stl) + "cannot read: not an STL file (" +
                                 std::to_string(garbage.size()) + " bytes)");
    const std::string obj = dir_.file("g.obj");
    test::writeText(obj, "v 1 2 three\n");
    EXPECT_EQ(failWith(obj),
              prefix(obj) + "cannot read: line 1: cannot parse 'three' in 'v 1 2 three'");
}

TEST_F(QuietMeshFailure, OnlyLines) {
    auto poly = vtkSmartPointer<vtkPolyData>::New();
    vtkNew<vtkPoints> points;
    for (int n = 0; n < 4; ++n) {
        points->InsertNextPoint(n, 0, 0);
    }
    poly->SetPoints(points);
    vtkNew<vtkCellArray> lines;
    for (vtkIdType n = 0; n < 3; ++n) {
        const vtkIdType ids[2] = {n, n + 1};
        lines->InsertNextCell(2, ids);
    }
    poly->SetLines(lines);
    const std::string vtp = dir_.file("lines.vtp");
    writeVtp(vtp, poly);
    EXPECT_EQ(failWith(vtp),
              prefix(vtp) + "contains no triangles (only 3 lines, which meshes do not draw)");
    const std::string obj = dir_.file("lines.obj");
    test::writeText(obj, "v 0 0 0\nv 1 0 0\nl 1 2\n");
    EXPECT_EQ(failWith(obj),
              prefix(obj) + "contains no triangles (only 1 line, which meshes do not draw)");
    const std::string empty = dir_.file("empty.obj");
    test::writeText(empty, "# nothing\n");
    EXPECT_EQ(failWith(empty), prefix(empty) + "contains no triangles");
}

TEST(VtkMeshReaderRealData, AortaSurface) {
    const auto path = test::sharedFile("anatomy/vmtk_aorta/aorta-surface.vtp");
    if (path.empty()) {
        GTEST_SKIP() << "shared data (anatomy/vmtk_aorta/aorta-surface.vtp) not available";
    }
    const auto mesh = readVtkMesh(path.string(), "Scalars_");
    EXPECT_EQ(mesh->triangles.size(), 12932u);
    EXPECT_EQ(mesh->positions.size(), 6468u);
    EXPECT_EQ(mesh->scalars.size(), 6468u);
    for (const auto& n : mesh->normals) {
        ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
    }
    EXPECT_FALSE(mesh->bounds().empty());
}

}  // namespace
}  // namespace strata
