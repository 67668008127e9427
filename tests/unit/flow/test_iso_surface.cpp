// IsoSurface against closed forms (a sphere's area and closedness, planes at exact grid values),
// the hard cases (flat regions, constant volumes, NaN voxels, degenerate gradients), several iso
// values at once, components of multi-component volumes, the world transform, and a direct
// vtkFlyingEdges3D call on the same data.

#include <gtest/gtest.h>

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <tuple>

#include "core/property.h"
#include "flow_test_support.h"
#include "processors/geometry/iso_surface.h"

namespace strata {
namespace {

using test::makeScalarVolume;

struct IsoNetwork {
    Network network;
    test::VolumeInput* input;
    IsoSurface* iso;
    test::Capture<Mesh>* capture;
    IsoNetwork() {
        input = &network.emplace<test::VolumeInput>("source");
        iso = &network.emplace<IsoSurface>("iso");
        capture = &network.emplace<test::Capture<Mesh>>("capture");
        network.connect("source.volume", "iso.volume");
        network.connect("iso.mesh", "capture.input");
    }
    const Mesh& extract(std::shared_ptr<const Volume> volume, double isoValue,
                        std::vector<double> more = {}) {
        input->set(std::move(volume));
        iso->property("isoValue")->setJson(isoValue, "t");
        iso->property("moreIsoValues")
            ->setJson(PropertyTraits<std::vector<double>>::toJson(more), "t");
        network.compile().run();
        return *capture->data;
    }
};

void expectUnitFiniteNormals(const Mesh& mesh) {
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        ASSERT_TRUE(std::isfinite(mesh.positions[i].x) && std::isfinite(mesh.positions[i].y) &&
                    std::isfinite(mesh.positions[i].z))
            << i;
        ASSERT_NEAR(glm::length(mesh.normals[i]), 1.0f, 1e-5f) << i;
    }
}

// Distance from a centre that avoids the grid's symmetry, so no sample equals the radius.
std::shared_ptr<Volume> sphere(glm::ivec3 dims, glm::dvec3 centre,
                               glm::dvec3 spacing = glm::dvec3(1.0)) {
    return makeScalarVolume(
        dims, [=](glm::dvec3 p) { return glm::length(p - centre); }, spacing);
}

TEST(IsoSurfaceProcessor, SphereIsClosedAndItsAreaApproaches4PiR2) {
    IsoNetwork net;
    std::vector<double> areaErrors;
    for (double r : {6.3, 12.3}) {
        SCOPED_TRACE(r);
        const Mesh& mesh = net.extract(sphere({40, 40, 40}, {19.5, 19.3, 19.7}), r);
        mesh.validate("test");
        const test::EdgeCounts edges = test::countEdges(mesh);
        EXPECT_GT(edges.edges, 100u);
        EXPECT_EQ(edges.notShared, 0u);    // watertight: every edge in exactly two triangles
        EXPECT_EQ(edges.notOpposite, 0u);  // and consistently oriented
        EXPECT_EQ(edges.degenerate, 0u);
        expectUnitFiniteNormals(mesh);
        const auto [area, volume] = test::areaAndVolume(mesh);
        const double exactArea = 4 * std::numbers::pi * r * r;
        const double exactVolume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
        // Marching-cubes triangles are chords of the sphere, so area and volume come out low
        // by O((cell / r)^2); measured: area -0.79 % at r = 6.3 and -0.21 % at r = 12.3 (volume
        // -1.5 % and -0.39 %). Bounds: area 1 % and 0.3 %, volume twice that; and the area
        // error must shrink like 1 / r^2 (ratio (12.3 / 6.3)^2 = 3.8, within 25 %).
        const double areaBound = r < 10 ? 0.01 : 0.003;
        EXPECT_NEAR(area / exactArea, 1.0, areaBound);
        EXPECT_NEAR(std::abs(volume) / exactVolume, 1.0, 2 * areaBound);
        areaErrors.push_back(1.0 - area / exactArea);
        for (const glm::vec3& p : mesh.positions) {
            // Every vertex interpolates the distance linearly along a cell edge: off by at most
            // the sagitta (cell / 2)^2 / (2 r).
            ASSERT_NEAR(glm::length(glm::dvec3(p) - glm::dvec3(19.5, 19.3, 19.7)), r,
                        0.25 / (2 * r) + 1e-5);
        }
    }
    ASSERT_EQ(areaErrors.size(), 2u);
    EXPECT_GT(areaErrors[0], 0.0);
    EXPECT_NEAR(areaErrors[0] / areaErrors[1], std::pow(12.3 / 6.3, 2),
                0.25 * std::pow(12.3 / 6.3, 2));
}

TEST(IsoSurfaceProcessor, GradientNormalsAgreeWithTheWinding) {
    IsoNetwork net;
    Mesh gradient = net.extract(sphere({24, 24, 24}, {11.6, 11.4, 11.3}), 7.7);
    net.iso->property("normals")->setJson("triangles", "t");
    const Mesh faces = net.extract(sphere({24, 24, 24}, {11.6, 11.4, 11.3}), 7.7);
    ASSERT_EQ(gradient.positions, faces.positions);
    for (std::size_t i = 0; i < faces.normals.size(); ++i) {
        ASSERT_GT(glm::dot(gradient.normals[i], faces.normals[i]), 0.9f) << i;
    }
}

TEST(IsoSurfaceProcessor, IsoValueOnGridValuesGivesTheExactPlane) {
    // f = x, iso 3: every vertex lies exactly on x = 3 (grid points), the plane is the full
    // (ny - 1) x (nz - 1) rectangle.
    IsoNetwork net;
    const Mesh& mesh =
        net.extract(makeScalarVolume({8, 5, 6}, [](glm::dvec3 p) { return p.x; }), 3.0);
    ASSERT_FALSE(mesh.triangles.empty());
    for (const glm::vec3& p : mesh.positions)
        ASSERT_EQ(p.x, 3.0f);
    EXPECT_NEAR(test::areaAndVolume(mesh).first, 4.0 * 5.0, 1e-5);
    expectUnitFiniteNormals(mesh);
    for (const glm::vec3& n : mesh.normals)
        EXPECT_NEAR(std::abs(n.x), 1.0f, 1e-6f);
}

TEST(IsoSurfaceProcessor, SphereThroughGridPointsStaysClosedAfterWelding) {
    // f = |p - c|^2 with integer c takes integer values on the grid, so iso 100 (r = 10) hits
    // many samples exactly (e.g. (c.x + 6, c.y + 8, c.z)). Flying edges makes one vertex per cut
    // edge there, several at the same grid point; the processor welds them.
    IsoNetwork net;
    const glm::dvec3 c(16, 16, 16);
    const Mesh& mesh = net.extract(
        makeScalarVolume({33, 33, 33}, [&](glm::dvec3 p) { return glm::dot(p - c, p - c); }),
        100.0);
    EXPECT_GT(net.iso->statistics()["weldedVertices"].get<int>(), 0);
    const test::EdgeCounts edges = test::countEdges(mesh);
    EXPECT_EQ(edges.degenerate, 0u);
    EXPECT_EQ(edges.notShared, 0u);
    expectUnitFiniteNormals(mesh);
    const auto [area, volume] = test::areaAndVolume(mesh);
    EXPECT_NEAR(area / (4 * std::numbers::pi * 100), 1.0, 0.01);
}

TEST(IsoSurfaceProcessor, FlatRegions) {
    IsoNetwork net;
    // f = clamp(x, 2, 5). iso 5: the plateau x >= 5 holds the iso value, the surface is its
    // boundary plane x = 5. iso 2: nothing is below 2, so there is no surface at all.
    const auto ramp =
        makeScalarVolume({9, 4, 4}, [](glm::dvec3 p) { return std::clamp(p.x, 2.0, 5.0); });
    const Mesh& plane = net.extract(ramp, 5.0);
    ASSERT_FALSE(plane.triangles.empty());
    for (const glm::vec3& p : plane.positions)
        ASSERT_EQ(p.x, 5.0f);
    expectUnitFiniteNormals(plane);
    EXPECT_TRUE(net.extract(ramp, 2.0).triangles.empty());

    // A ridge f = -|x - 4| with iso 0 on it: both sides of x = 4 cut there, the central gradient
    // is exactly 0, and the surface is two coincident sheets. Normals must still be unit.
    const Mesh& ridge = net.extract(
        makeScalarVolume({9, 4, 4}, [](glm::dvec3 p) { return -std::abs(p.x - 4); }), 0.0);
    expectUnitFiniteNormals(ridge);
    for (const glm::vec3& p : ridge.positions)
        ASSERT_EQ(p.x, 4.0f);

    // A single sample equal to the iso value in a sea below it: the surface shrinks to that
    // point, all its triangles are zero-area and dropped.
    const Mesh& point = net.extract(
        makeScalarVolume({5, 5, 5}, [](glm::dvec3 p) { return p == glm::dvec3(2) ? 1.0 : 0.0; }),
        1.0);
    EXPECT_TRUE(point.triangles.empty());
    EXPECT_GT(net.iso->statistics()["droppedTriangles"].get<int>(), 0);
}

TEST(IsoSurfaceProcessor, ConstantVolumesAndSlicesGiveEmptyMeshes) {
    IsoNetwork net;
    const auto constant = makeScalarVolume({6, 6, 6}, [](glm::dvec3) { return 7.0; });
    for (double iso : {3.0, 7.0, 10.0}) {
        const Mesh& mesh = net.extract(constant, iso);
        EXPECT_TRUE(mesh.triangles.empty()) << iso;
        EXPECT_TRUE(mesh.positions.empty()) << iso;
    }
    EXPECT_TRUE(net.extract(sphere({8, 8, 1}, {3.5, 3.5, 0}), 2.0).triangles.empty());
}

TEST(IsoSurfaceProcessor, SeveralIsoValuesInOneMesh) {
    IsoNetwork net;
    const auto volume = sphere({32, 32, 32}, {15.4, 15.6, 15.3});
    const std::size_t inner = net.extract(volume, 5.3).positions.size();
    const std::size_t outer = net.extract(volume, 11.3).positions.size();
    // 11.3 twice and in both places: duplicates count once.
    const Mesh& both = net.extract(volume, 11.3, {5.3, 11.3});
    EXPECT_EQ(both.positions.size(), inner + outer);
    EXPECT_EQ(test::countEdges(both).notShared, 0u);
    ASSERT_EQ(both.scalars.size(), both.positions.size());
    for (std::size_t i = 0; i < both.positions.size(); ++i) {
        const double r = glm::length(glm::dvec3(both.positions[i]) - glm::dvec3(15.4, 15.6, 15.3));
        ASSERT_TRUE(both.scalars[i] == 5.3f || both.scalars[i] == 11.3f) << both.scalars[i];
        ASSERT_NEAR(r, both.scalars[i], 0.05) << i;  // each vertex is on its own surface
    }
}

TEST(IsoSurfaceProcessor, ComponentOfAMultiComponentVolume) {
    IsoNetwork net;
    const glm::dvec3 c(9.4, 9.6, 9.3);
    const auto two = test::makeVolume(
        {20, 20, 20}, 2, [&](glm::dvec3 p) { return glm::dvec4(0.5, glm::length(p - c), 0, 0); });
    const std::vector<glm::vec3> scalarMesh = net.extract(sphere({20, 20, 20}, c), 6.1).positions;
    net.iso->property("component")->setJson(1, "t");
    EXPECT_EQ(net.extract(two, 6.1).positions, scalarMesh);
    net.iso->property("component")->setJson(2, "t");
    try {
        net.extract(two, 6.1);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find(
                      "IsoSurface: component 2 of volume 'test', which has 2 components"),
                  std::string::npos)
            << e.what();
    }
}

TEST(IsoSurfaceProcessor, NonFiniteVoxelsCountAsEmpty) {
    IsoNetwork net;
    const glm::dvec3 c(9.5, 9.5, 9.5);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto clean =
        makeScalarVolume({20, 20, 20}, [&](glm::dvec3 p) { return 10.0 - glm::length(p - c); });
    // NaN and Inf outside the ball (where f < 4 anyway) change nothing; one inside opens a
    // small cavity around it, which must be closed and finite too.
    const auto outside = makeScalarVolume({20, 20, 20}, [&](glm::dvec3 p) {
        if (p == glm::dvec3(1, 1, 1))
            return nan;
        if (p == glm::dvec3(18, 2, 3))
            return std::numeric_limits<double>::infinity();
        return 10.0 - glm::length(p - c);
    });
    ASSERT_EQ(outside->nonFiniteCount, 2u);
    const std::vector<glm::vec3> reference = net.extract(clean, 4.0).positions;
    EXPECT_EQ(net.extract(outside, 4.0).positions, reference);
    const auto inside = makeScalarVolume({20, 20, 20}, [&](glm::dvec3 p) {
        return p == glm::dvec3(9, 9, 10) ? nan : 10.0 - glm::length(p - c);
    });
    const Mesh& withCavity = net.extract(inside, 4.0);
    EXPECT_GT(withCavity.positions.size(), reference.size());
    expectUnitFiniteNormals(withCavity);
    EXPECT_EQ(test::countEdges(withCavity).notShared, 0u);
}

TEST(IsoSurfaceProcessor, KeepsTheVolumesWorldTransform) {
    IsoNetwork net;
    const glm::dvec3 c(7.4, 7.6, 7.3);
    const std::vector<glm::vec3> index = net.extract(sphere({16, 16, 16}, c), 5.2).positions;
    // Oblique: rotated 30 degrees about z, anisotropic spacing, moved.
    const double a = std::numbers::pi / 6;
    const glm::dmat3 rotation(glm::dvec3(std::cos(a), std::sin(a), 0),
                              glm::dvec3(-std::sin(a), std::cos(a), 0), glm::dvec3(0, 0, 1));
    auto world = sphere({16, 16, 16}, c);
    auto moved = std::make_shared<Volume>(*world);
    moved->spacing = {0.5, 2.0, 1.5};
    moved->origin = {100, -20, 3};
    moved->orientation = rotation;
    const Mesh& mesh = net.extract(moved, 5.2);
    ASSERT_EQ(mesh.positions.size(), index.size());
    const glm::dmat4 m = moved->indexToWorld();
    for (std::size_t i = 0; i < index.size(); ++i) {
        const glm::dvec3 expected(m * glm::dvec4(glm::dvec3(index[i]), 1.0));
        ASSERT_NEAR(glm::length(glm::dvec3(mesh.positions[i]) - expected), 0.0, 1e-4) << i;
    }
    // Normals stay perpendicular to the surface: orthogonal to the triangles' edges (checked
    // against the area-weighted face normals of the transformed mesh).
    Mesh faces = mesh;
    faces.computeNormals();
    for (std::size_t i = 0; i < mesh.normals.size(); ++i) {
        ASSERT_GT(glm::dot(mesh.normals[i], faces.normals[i]), 0.9f) << i;
    }
}

TEST(IsoSurfaceProcessor, MatchesADirectFlyingEdgesCall) {
    const auto volume = sphere({30, 28, 26}, {14.2, 13.7, 12.9});
    IsoNetwork net;
    const Mesh& mesh = net.extract(volume, 9.1);

    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(30, 28, 26);
    auto array = vtkSmartPointer<vtkFloatArray>::New();
    array->SetNumberOfTuples(30 * 28 * 26);
    std::memcpy(array->GetPointer(0), volume->bytes.data(), volume->bytes.size());
    image->GetPointData()->SetScalars(array);
    auto fe = vtkSmartPointer<vtkFlyingEdges3D>::New();
    fe->SetInputData(image);
    fe->SetValue(0, 9.1);
    fe->SetComputeNormals(true);
    fe->Update();
    vtkPolyData* direct = fe->GetOutput();
    ASSERT_EQ(mesh.positions.size(), static_cast<std::size_t>(direct->GetNumberOfPoints()));
    ASSERT_EQ(mesh.triangles.size(), static_cast<std::size_t>(direct->GetNumberOfPolys()));
    for (vtkIdType i = 0; i < direct->GetNumberOfPoints(); ++i) {
        double p[3], n[3];
        direct->GetPoint(i, p);
        direct->GetPointData()->GetNormals()->GetTuple(i, n);
        const auto k = static_cast<std::size_t>(i);
        ASSERT_EQ(mesh.positions[k], glm::vec3(glm::dvec3(p[0], p[1], p[2]))) << i;
        ASSERT_NEAR(glm::length(glm::dvec3(mesh.normals[k]) - glm::dvec3(n[0], n[1], n[2])), 0.0,
                    1e-6)
            << i;
    }
}

TEST(FloatListProperty, JsonRoundTripAndMessages) {
    FloatListProperty list("isoValues", "Iso values", {1.5, 2.0}, "help");
    EXPECT_TRUE(list.isDefault());
    EXPECT_EQ(list.typeName(), "floatList");
    EXPECT_EQ(list.toJson(), Json::parse("[1.5, 2.0]"));
    list.setJson(Json::parse("[-1, 0.25, 1e10]"), "p.isoValues");
    EXPECT_EQ(list.get(), (std::vector<double>{-1, 0.25, 1e10}));
    EXPECT_FALSE(list.isDefault());
    list.setJson(Json::array(), "p.isoValues");
    EXPECT_TRUE(list.get().empty());
    list.resetToDefault();
    EXPECT_EQ(list.get(), (std::vector<double>{1.5, 2.0}));
    const auto message = [&](const Json& j) {
        try {
            list.setJson(j, "p.isoValues");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_EQ(message(1.5), "p.isoValues: expected an array of numbers, got number 1.5");
    EXPECT_EQ(message(Json::parse("[1, \"x\"]")),
              "p.isoValues[1]: expected a number, got string \"x\"");
    EXPECT_EQ(list.get(), (std::vector<double>{1.5, 2.0}));  // a failed set changes nothing
}

}  // namespace
}  // namespace strata

namespace strata {
namespace {

// Two data-parallel ranks' overlapping pieces of a volume (Volume::cropped, as VolumeSource
// reads them) give the same triangles wherever both hold every cell they need, to the last bit:
// the vertices are placed from their edges in the whole grid's index space, so a triangle near
// the face between two bricks is the same on both ranks and its fragments land in exactly one
// brick; the whole grid's surface has the same triangles there too, so pieces render what one
// process renders. (VTK's own float positions differ between the three: the test fails
// without that.) The data is 8-bit with many samples equal to the iso value (vertices on grid
// points, welded, and degenerate triangles dropped), far from the grid's origin, where float
// positions are coarse.
TEST(IsoSurfaceProcessor, APieceGivesTheWholeSurfacesTrianglesInside) {
    const glm::ivec3 dims(660, 10, 12);
    auto whole = std::make_shared<Volume>();
    whole->dimensions = dims;
    whole->format = VoxelFormat::UInt8;
    whole->spacing = glm::dvec3(1.0 / 640.0);
    whole->bytes.resize(whole->voxelCount());
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                whole->bytes[(std::size_t(z) * dims.y + y) * dims.x + x] =
                    static_cast<std::uint8_t>(
                        127.5 *
                        (1.0 + std::cos(2.0 * std::numbers::pi * x / 7.3 + 0.9 * y + 0.7 * z)));
    whole->updateStatistics();
    const auto low = whole->cropped(VoxelBox{{560, 0, 0}, {640, 9, 11}});
    const auto high = whole->cropped(VoxelBox{{596, 0, 0}, {659, 9, 11}});
    // The triangles with every vertex in x in [600, 635] voxels, as sorted vertex triples.
    auto inside = [&](const Mesh& m) {
        std::vector<std::array<float, 9>> out;
        for (const glm::uvec3& t : m.triangles) {
            std::array<glm::vec3, 3> v{m.positions[t.x], m.positions[t.y], m.positions[t.z]};
            bool in = true;
            for (const glm::vec3& p : v)
                in = in && p.x >= 600.0f / 640.0f && p.x <= 635.0f / 640.0f;
            if (!in)
                continue;
            // Rotate so the smallest vertex comes first (the winding stays).
            auto less = [](const glm::vec3& a, const glm::vec3& b) {
                return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
            };
            const int first =
                less(v[1], v[0]) ? (less(v[2], v[1]) ? 2 : 1) : (less(v[2], v[0]) ? 2 : 0);
            std::array<float, 9> key{};
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c)
                    key[std::size_t(k * 3 + c)] = v[std::size_t((first + k) % 3)][c];
            out.push_back(key);
        }
        std::sort(out.begin(), out.end());
        return out;
    };
    IsoNetwork a, b, c;
    const auto fromLow = inside(a.extract(low, 128.0));
    const auto fromHigh = inside(b.extract(high, 128.0));
    ASSERT_GT(fromLow.size(), 1000u);
    ASSERT_EQ(fromHigh.size(), fromLow.size());
    for (std::size_t i = 0; i < fromLow.size(); ++i)
        ASSERT_EQ(fromHigh[i], fromLow[i]) << "triangle " << i;
    const auto fromWhole = inside(c.extract(whole, 128.0));
    ASSERT_EQ(fromWhole.size(), fromLow.size());
    for (std::size_t i = 0; i < fromWhole.size(); ++i)
        ASSERT_EQ(fromWhole[i], fromLow[i]) << "triangle " << i;
}

}  // namespace
}  // namespace strata
