// VTK XML grids, multiblocks and series (io/vtk_dataset_reader.h) through the volume and mesh
// readers: the shipped blood-vessel flow, resampling exactness, NaN outside the data, series
// steps and what re-runs when the time changes, and bad files.

#include <gtest/gtest.h>
#include <vtkCellData.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkRectilinearGrid.h>
#include <vtkStructuredGrid.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLMultiBlockDataWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLRectilinearGridWriter.h>
#include <vtkXMLStructuredGridWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/network.h"
#include "io/volume_reader.h"
#include "io/vtk_mesh_reader.h"
#include "io_test_support.h"
#include "processors/geometry/bounding_box_mesh.h"
#include "processors/sources/mesh_source.h"
#include "processors/sources/volume_source.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

const std::string kVessels =
    std::string(STRATA_PROJECT_DATA_DIR) + "/blood_vessels/T0000000500.pvtu";

// f(x, y, z) = x + 10 y + 100 z: linear, so trilinear interpolation is exact anywhere.
double linear(double x, double y, double z) {
    return x + 10.0 * y + 100.0 * z;
}

// Voxels of size 1 with lower corners at the given integer cells; cell data "c" = linear() of
// the cell centre (plus `offset`), point data "p" = linear() of the point.
vtkSmartPointer<vtkUnstructuredGrid> voxelGrid(const std::vector<glm::ivec3>& cells,
                                               double offset = 0.0) {
    auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
    vtkNew<vtkPoints> points;
    vtkNew<vtkDoubleArray> p;
    p->SetName("p");
    vtkNew<vtkFloatArray> c;
    c->SetName("c");
    vtkNew<vtkFloatArray> v;
    v->SetName("v");
    v->SetNumberOfComponents(3);
    for (const auto& cell : cells) {
        vtkIdType ids[8];
        int n = 0;
        for (int dz = 0; dz < 2; ++dz) {
            for (int dy = 0; dy < 2; ++dy) {
                for (int dx = 0; dx < 2; ++dx) {
                    const double x = cell.x + dx, y = cell.y + dy, z = cell.z + dz;
                    ids[n++] = points->InsertNextPoint(x, y, z);
                    p->InsertNextValue(linear(x, y, z));
                }
            }
        }
        grid->InsertNextCell(VTK_VOXEL, 8, ids);
        c->InsertNextValue(
            static_cast<float>(linear(cell.x + 0.5, cell.y + 0.5, cell.z + 0.5) + offset));
        v->InsertNextTuple3(1.0, 2.0, static_cast<double>(cell.z));
    }
    grid->SetPoints(points);
    grid->GetPointData()->AddArray(p);
    grid->GetCellData()->AddArray(c);
    grid->GetCellData()->AddArray(v);
    return grid;
}

// Every cell of a 4 x 3 x 2 box.
std::vector<glm::ivec3> box() {
    std::vector<glm::ivec3> cells;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i)
                cells.emplace_back(i, j, k);
    return cells;
}

void writeVtu(vtkUnstructuredGrid* grid, const std::string& path, bool ascii = false) {
    vtkNew<vtkXMLUnstructuredGridWriter> writer;
    writer->SetInputData(grid);
    writer->SetFileName(path.c_str());
    if (ascii) {
        writer->SetDataModeToAscii();
    }
    ASSERT_EQ(writer->Write(), 1);
}

// A .pvtu naming the given pieces, declaring cell arrays c and v and point array p.
void writePvtu(const std::string& path, const std::vector<std::string>& pieces) {
    std::ostringstream s;
    s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"0.1\" "
         "byte_order=\"LittleEndian\">\n<PUnstructuredGrid GhostLevel=\"0\">\n"
         "<PPoints><PDataArray type=\"Float32\" NumberOfComponents=\"3\"/></PPoints>\n"
         "<PPointData><PDataArray type=\"Float64\" Name=\"p\"/></PPointData>\n"
         "<PCellData><PDataArray type=\"Float32\" Name=\"c\"/>"
         "<PDataArray type=\"Float32\" Name=\"v\" NumberOfComponents=\"3\"/></PCellData>\n";
    for (const auto& piece : pieces) {
        s << "<Piece Source=\"" << piece << "\"/>\n";
    }
    s << "</PUnstructuredGrid>\n</VTKFile>\n";
    writeText(path, s.str());
}

void writePvd(const std::string& path, const std::vector<std::pair<double, std::string>>& steps) {
    std::ostringstream s;
    s << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (const auto& [time, file] : steps) {
        s << "  <DataSet timestep=\"" << time << "\" part=\"0\" file=\"" << file << "\"/>\n";
    }
    s << "</Collection>\n</VTKFile>\n";
    writeText(path, s.str());
}

VolumeReadOptions options(const std::string& field, glm::ivec3 resolution) {
    VolumeReadOptions o;
    o.field = field;
    o.resolution = resolution;
    return o;
}

std::size_t finiteCount(const Volume& v) {
    std::size_t n = 0;
    for (int k = 0; k < v.dimensions.z; ++k)
        for (int j = 0; j < v.dimensions.y; ++j)
            for (int i = 0; i < v.dimensions.x; ++i)
                n += std::isfinite(v.value(i, j, k)) ? 1 : 0;
    return n;
}

// --- the shipped blood-vessel flow ------------------------------------------------------

TEST(VesselFlow, CellDataRasterisesExactlyOntoTheLattice) {
    const auto density = readVolume(kVessels, options("density", {68, 47, 118}));
    EXPECT_EQ(density->dimensions, glm::ivec3(68, 47, 118));
    EXPECT_EQ(density->components, 1);
    // Cell centres of the 68 x 47 x 118 lattice of unit voxels whose lower corners run
    // x 53..120, y 50..96, z 64..181.
    EXPECT_EQ(density->spacing, glm::dvec3(1.0));
    EXPECT_EQ(density->origin, glm::dvec3(53.5, 50.5, 64.5));
    // 39,353 fluid voxels (no voxel twice); every other sample lies outside the data.
    EXPECT_EQ(finiteCount(*density), 39353u);
    EXPECT_EQ(density->nonFiniteCount, 68u * 47u * 118u - 39353u);
    EXPECT_NEAR(density->valueRange.x, 0.220, 0.0005);
    EXPECT_NEAR(density->valueRange.y, 0.523, 0.0005);

    const auto shear = readVolume(kVessels, options("shearstress", {68, 47, 118}));
    EXPECT_NEAR(shear->valueRange.x, 6.2e-5, 0.05e-5);
    EXPECT_NEAR(shear->valueRange.y, 0.0173, 0.00005);
}

TEST(VesselFlow, VelocityHasThreeComponents) {
    const auto velocity = readVolume(kVessels, options("velocity", {68, 47, 118}));
    EXPECT_EQ(velocity->components, 3);
    double maxSpeed = 0.0;
    for (int k = 0; k < 118; ++k)
        for (int j = 0; j < 47; ++j)
            for (int i = 0; i < 68; ++i) {
                const glm::vec3 v(velocity->value(i, j, k, 0), velocity->value(i, j, k, 1),
                                  velocity->value(i, j, k, 2));
                if (std::isfinite(v.x)) {
                    maxSpeed = std::max(maxSpeed, double(glm::length(v)));
                }
            }
    EXPECT_NEAR(maxSpeed, 0.362, 0.0005);
}

TEST(VesselFlow, MeshSourceTakesTheOuterSurface) {
    const auto mesh = readVtkMesh(kVessels);
    ASSERT_FALSE(mesh->triangles.empty());
    glm::vec3 lo(1e9f), hi(-1e9f);
    for (const auto& p : mesh->positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    EXPECT_EQ(lo, glm::vec3(53, 50, 64));
    EXPECT_EQ(hi, glm::vec3(121, 97, 182));
}

TEST(VesselFlow, UnknownFieldListsPointAndCellArrays) {
    EXPECT_EQ(errorMessage([] {
                  readVolume(kVessels, options("speed", {8, 8, 8}));
              }),
              "VolumeSource: '" + kVessels +
                  "': field 'speed' not found (point data: node_value, simerr_type; cell data: "
                  "density, velocity, shearstress)");
}

// --- resampling ---------------------------------------------------------------------------

TEST(Resample, CellDataOnTheLatticeIsExact) {
    TempDir dir;
    writeVtu(voxelGrid(box()), dir.file("box.vtu"));
    const auto v = readVolume(dir.file("box.vtu"), options("c", {4, 3, 2}));
    EXPECT_EQ(v->origin, glm::dvec3(0.5));
    EXPECT_EQ(v->spacing, glm::dvec3(1.0));
    EXPECT_EQ(v->nonFiniteCount, 0u);
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 4; ++i)
                EXPECT_EQ(v->value(i, j, k), linear(i + 0.5, j + 0.5, k + 0.5)) << i << j << k;
}

TEST(Resample, PointDataOnTheGridIsExact) {
    TempDir dir;
    writeVtu(voxelGrid(box()), dir.file("box.vtu"));
    // Points 0..4 x 0..3 x 0..2: 5 x 4 x 3 samples from corner to corner hit every point.
    const auto v = readVolume(dir.file("box.vtu"), options("p", {5, 4, 3}));
    EXPECT_EQ(v->origin, glm::dvec3(0.0));
    EXPECT_EQ(v->nonFiniteCount, 0u);
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 5; ++i)
                EXPECT_NEAR(v->value(i, j, k), linear(i, j, k), 1e-4) << i << j << k;
    // Between the points the field is still linear, so interpolation stays exact.
    const auto fine = readVolume(dir.file("box.vtu"), options("p", {9, 7, 5}));
    EXPECT_NEAR(fine->value(3, 3, 1), linear(1.5, 1.5, 0.5), 1e-4);
}

TEST(Resample, OutsideTheDataIsNanNotZero) {
    TempDir dir;
    // An L of three voxels in a 2 x 2 x 1 box: the fourth cell is empty.
    writeVtu(voxelGrid({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}), dir.file("l.vtu"));
    const auto v = readVolume(dir.file("l.vtu"), options("c", {2, 2, 1 + 1}));
    // z has 2 samples over one cell: both at its centre rows of two equal half cells.
    EXPECT_EQ(v->nonFiniteCount, 2u);
    EXPECT_TRUE(std::isnan(v->value(1, 1, 0)));
    EXPECT_TRUE(std::isnan(v->value(1, 1, 1)));
    EXPECT_EQ(v->value(1, 0, 0), linear(1.5, 0.5, 0.5));
}

TEST(Resample, RectilinearAndStructuredGrids) {
    TempDir dir;
    vtkNew<vtkRectilinearGrid> rect;
    rect->SetDimensions(3, 2, 2);
    vtkNew<vtkDoubleArray> xs, ys, zs;
    for (double x : {0.0, 0.5, 1.0})
        xs->InsertNextValue(x);
    for (double y : {2.0, 3.0})
        ys->InsertNextValue(y);
    for (double z : {-1.0, 1.0})
        zs->InsertNextValue(z);
    rect->SetXCoordinates(xs);
    rect->SetYCoordinates(ys);
    rect->SetZCoordinates(zs);
    vtkNew<vtkDoubleArray> f;
    f->SetName("f");
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i)
                f->InsertNextValue(linear(xs->GetValue(i), ys->GetValue(j), zs->GetValue(k)));
    rect->GetPointData()->AddArray(f);
    vtkNew<vtkXMLRectilinearGridWriter> rw;
    rw->SetInputData(rect);
    rw->SetFileName(dir.file("r.vtr").c_str());
    ASSERT_EQ(rw->Write(), 1);
    const auto r = readVolume(dir.file("r.vtr"), options("f", {3, 2, 2}));
    EXPECT_EQ(r->spacing, glm::dvec3(0.5, 1.0, 2.0));
    EXPECT_EQ(r->origin, glm::dvec3(0.0, 2.0, -1.0));
    EXPECT_NEAR(r->value(2, 1, 1), linear(1.0, 3.0, 1.0), 1e-4);

    vtkNew<vtkStructuredGrid> structured;
    structured->SetDimensions(3, 2, 2);
    vtkNew<vtkPoints> points;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 3; ++i)
                points->InsertNextPoint(xs->GetValue(i), ys->GetValue(j), zs->GetValue(k));
    structured->SetPoints(points);
    structured->GetPointData()->AddArray(f);
    vtkNew<vtkXMLStructuredGridWriter> sw;
    sw->SetInputData(structured);
    sw->SetFileName(dir.file("s.vts").c_str());
    ASSERT_EQ(sw->Write(), 1);
    const auto s = readVolume(dir.file("s.vts"), options("f", {5, 3, 3}));
    EXPECT_EQ(s->nonFiniteCount, 0u);
    EXPECT_NEAR(s->value(1, 1, 1), linear(0.25, 2.5, 0.0), 1e-4);
}

TEST(Resample, ParallelPiecesAndMultiblocksJoin) {
    TempDir dir;
    std::vector<glm::ivec3> lower, upper;
    for (const auto& c : box())
        (c.z == 0 ? lower : upper).push_back(c);
    writeVtu(voxelGrid(lower), dir.file("p0.vtu"));
    writeVtu(voxelGrid(upper), dir.file("p1.vtu"), true);
    writePvtu(dir.file("whole.pvtu"), {"p0.vtu", "p1.vtu"});
    const auto v = readVolume(dir.file("whole.pvtu"), options("c", {4, 3, 2}));
    EXPECT_EQ(v->nonFiniteCount, 0u);
    EXPECT_EQ(v->value(3, 2, 1), linear(3.5, 2.5, 1.5));

    vtkNew<vtkMultiBlockDataSet> blocks;
    blocks->SetNumberOfBlocks(2);
    blocks->SetBlock(0, voxelGrid(lower));
    blocks->SetBlock(1, voxelGrid(upper));
    vtkNew<vtkXMLMultiBlockDataWriter> mw;
    mw->SetInputData(blocks);
    mw->SetFileName(dir.file("blocks.vtm").c_str());
    ASSERT_EQ(mw->Write(), 1);
    const auto m = readVolume(dir.file("blocks.vtm"), options("v", {4, 3, 2}));
    EXPECT_EQ(m->components, 3);
    EXPECT_EQ(m->value(0, 0, 1, 2), 1.0);
    EXPECT_EQ(readVtkMesh(dir.file("blocks.vtm"))->triangles.size(),
              readVtkMesh(dir.file("whole.pvtu"))->triangles.size());
}

// --- series --------------------------------------------------------------------------------

// Three steps at times 0, 0.5 and 2 whose cell values differ by 1000 * step.
void writeSeries(const TempDir& dir) {
    std::filesystem::create_directories(dir.path() / "run");
    for (int s = 0; s < 3; ++s) {
        writeVtu(voxelGrid(box(), 1000.0 * s), dir.file("run/t" + std::to_string(s) + ".vtu"));
    }
    writePvd(dir.file("run.pvd"), {{0.5, "run/t1.vtu"}, {0.0, "run/t0.vtu"}, {2.0, "run/t2.vtu"}});
}

TEST(Series, IndexAndTimeValuePickTheStep) {
    TempDir dir;
    writeSeries(dir);
    auto at = [&](SeriesTime::Mode mode, double value, SeriesInfo* info = nullptr) {
        VolumeReadOptions o = options("c", {4, 3, 2});
        o.time = {mode, value};
        return readVolume(dir.file("run.pvd"), o, "VolumeSource", info)->value(0, 0, 0) -
               linear(0.5, 0.5, 0.5);
    };
    SeriesInfo info;
    EXPECT_EQ(at(SeriesTime::Mode::Index, 1, &info), 1000.0);
    EXPECT_EQ(info.steps, 3u);
    EXPECT_EQ(info.step, 1u);
    EXPECT_EQ(info.time, 0.5);
    EXPECT_EQ(at(SeriesTime::Mode::Index, 2.2), 2000.0);
    EXPECT_EQ(at(SeriesTime::Mode::Value, 0.75), 1000.0);
    EXPECT_EQ(at(SeriesTime::Mode::Value, -3.0), 0.0);
    EXPECT_EQ(at(SeriesTime::Mode::Value, 2.0), 2000.0);
    EXPECT_EQ(errorMessage([&] { at(SeriesTime::Mode::Index, 3); }),
              "VolumeSource: '" + dir.file("run.pvd") +
                  "': time index 3 is out of range (the series has 3 steps, 0 to 2)");
    EXPECT_EQ(readVtkMesh(dir.file("run.pvd"), "", "MeshSource", {SeriesTime::Mode::Index, 2})
                  ->triangles.size(),
              readVtkMesh(dir.file("run/t2.vtu"))->triangles.size());
}

TEST(Series, ATimeChangeRerunsOnlyTheSourceAndWhatReadsIt) {
    TempDir dir;
    writeSeries(dir);
    Network network;
    auto& flow = network.emplace<VolumeSource>("flow");
    flow.property("file")->setJson(dir.file("run.pvd"), "file");
    flow.property("field")->setJson("c", "field");
    flow.property("resolution")->setJson(Json::array({4, 3, 2}), "resolution");
    auto& wall = network.emplace<MeshSource>("wall");
    wall.property("file")->setJson(dir.file("run/t0.vtu"), "file");
    network.emplace<BoundingBoxMesh>("box");
    network.connect("flow.volume", "box.volume");
    const ExecutionPlan plan = network.compile({"box", "wall"});
    EXPECT_EQ(plan.run().ran.size(), 3u);
    flow.property("time")->setJson(2, "time");
    const RunStatistics second = plan.run();
    EXPECT_TRUE(second.didRun("flow"));
    EXPECT_TRUE(second.didRun("box"));
    EXPECT_FALSE(second.didRun("wall"));
    EXPECT_EQ(second.ran.size(), 2u);
    EXPECT_EQ(flow.statistics()["series"]["step"], 2);
    EXPECT_EQ(flow.statistics()["series"]["time"], 2.0);
    // The same time again changes nothing.
    flow.property("time")->setJson(2, "time");
    EXPECT_TRUE(plan.run().ran.empty());
}

// --- bad files -------------------------------------------------------------------------------

TEST(BadDatasets, MissingPieceNamesThePiece) {
    TempDir dir;
    writeVtu(voxelGrid(box()), dir.file("p0.vtu"));
    writePvtu(dir.file("whole.pvtu"), {"p0.vtu", "p1.vtu"});
    EXPECT_EQ(errorMessage([&] {
                  readVolume(dir.file("whole.pvtu"), options("c", {4, 3, 2}));
              }),
              "VolumeSource: '" + dir.file("whole.pvtu") +
                  "': cannot read: piece 2 of 2 'p1.vtu': file not found");
    EXPECT_EQ(errorMessage([&] { readVtkMesh(dir.file("whole.pvtu")); }),
              "MeshSource: '" + dir.file("whole.pvtu") +
                  "': cannot read: piece 2 of 2 'p1.vtu': file not found");
}

TEST(BadDatasets, PieceWithoutADeclaredArray) {
    TempDir dir;
    auto grid = voxelGrid(box());
    grid->GetCellData()->RemoveArray("v");
    writeVtu(grid, dir.file("p0.vtu"));
    writePvtu(dir.file("whole.pvtu"), {"p0.vtu"});
    EXPECT_EQ(errorMessage([&] {
                  readVolume(dir.file("whole.pvtu"), options("c", {4, 3, 2}));
              }),
              "VolumeSource: '" + dir.file("whole.pvtu") +
                  "': cannot read: piece 1 of 1 'p0.vtu': it has no cell-data array 'v', which "
                  "the .pvtu declares (it has: c)");
}

TEST(BadDatasets, SeriesWithAMissingStep) {
    TempDir dir;
    writeSeries(dir);
    std::filesystem::remove(dir.file("run/t1.vtu"));
    EXPECT_EQ(errorMessage([&] {
                  readVolume(dir.file("run.pvd"), options("c", {4, 3, 2}));
              }),
              "VolumeSource: '" + dir.file("run.pvd") +
                  "': cannot read: step 1 of 3 (time 0.5) 'run/t1.vtu': file not found");
}

TEST(BadDatasets, TruncatedAndCorruptGrids) {
    TempDir dir;
    writeVtu(voxelGrid(box()), dir.file("cut.vtu"));
    test::cutFileToHalf(dir.file("cut.vtu"));
    const std::string cut = errorMessage([&] {
        readVolume(dir.file("cut.vtu"), options("c", {4, 3, 2}));
    });
    EXPECT_EQ(cut.rfind("VolumeSource: '" + dir.file("cut.vtu") + "': cannot read: ", 0), 0u)
        << cut;
    EXPECT_EQ(cut.find('\n'), std::string::npos);
    const std::string cutMesh = errorMessage([&] { readVtkMesh(dir.file("cut.vtu")); });
    EXPECT_EQ(cutMesh.rfind("MeshSource: '" + dir.file("cut.vtu") + "': cannot read: ", 0), 0u)
        << cutMesh;

    // A header that claims far more cells than the file holds is refused before VTK allocates.
    writeVtu(voxelGrid(box()), dir.file("big.vtu"), true);
    std::ifstream in(dir.file("big.vtu"));
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto at = text.find("NumberOfCells=\"24\"");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 18, "NumberOfCells=\"2400000000\"");
    writeText(dir.file("big.vtu"), text);
    const std::string big = errorMessage([&] {
        readVolume(dir.file("big.vtu"), options("c", {4, 3, 2}));
    });
    EXPECT_EQ(big.rfind("VolumeSource: '" + dir.file("big.vtu") +
                            "': cannot read: CellData array 'c': header claims 2400000000 cells",
                        0),
              0u)
        << big;

    writeText(dir.file("noise.vtu"), "\x01\x02 not xml at all");
    EXPECT_EQ(errorMessage([&] { readVtkMesh(dir.file("noise.vtu")); }),
              "MeshSource: '" + dir.file("noise.vtu") +
                  "': cannot read: not a VTK XML file (no <VTKFile> element)");
}

TEST(BadDatasets, ContentMustMatchTheExtension) {
    TempDir dir;
    vtkNew<vtkPolyData> poly;
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(poly);
    writer->SetFileName(dir.file("surface.vtu").c_str());
    ASSERT_EQ(writer->Write(), 1);
    EXPECT_EQ(errorMessage([&] { readVtkMesh(dir.file("surface.vtu")); }),
              "MeshSource: '" + dir.file("surface.vtu") +
                  "': cannot read: the file holds a VTK XML PolyData, expected UnstructuredGrid "
                  "(as its extension .vtu says)");
}

TEST(BadDatasets, MultiblockWithAMissingBlock) {
    TempDir dir;
    vtkNew<vtkMultiBlockDataSet> blocks;
    blocks->SetNumberOfBlocks(2);
    blocks->SetBlock(0, voxelGrid(box()));
    blocks->SetBlock(1, voxelGrid({{5, 5, 5}}));
    vtkNew<vtkXMLMultiBlockDataWriter> mw;
    mw->SetInputData(blocks);
    mw->SetFileName(dir.file("blocks.vtm").c_str());
    ASSERT_EQ(mw->Write(), 1);
    std::filesystem::remove(dir.file("blocks/blocks_1.vtu"));
    EXPECT_EQ(errorMessage([&] { readVtkMesh(dir.file("blocks.vtm")); }),
              "MeshSource: '" + dir.file("blocks.vtm") +
                  "': cannot read: block 2 of 2 'blocks/blocks_1.vtu': file not found");
}

}  // namespace
}  // namespace strata
