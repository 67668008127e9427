// writeVtkMesh round trips: every format it writes reads back through readVtkMesh (VTK's
// readers) with the same triangles, positions, normals and colours where the format holds them.

#include "io/vtk_mesh_writer.h"

#include <gtest/gtest.h>

#include "io/vtk_mesh_reader.h"
#include "io_test_support.h"

namespace strata {
namespace {

// Two triangles sharing an edge, with distinct normals and colours per vertex.
Mesh quad() {
    Mesh mesh;
    mesh.positions = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {0, 2, 0.5f}};
    mesh.normals = {{0, 0, 1}, {0, 0.6f, 0.8f}, {0.6f, 0, 0.8f}, {0, 0, 1}};
    mesh.colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0.5f}, {0.5f, 0.5f, 0.5f, 1}};
    mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
    return mesh;
}

class MeshWriterRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(MeshWriterRoundTrip, ReadsBackTheSameMesh) {
    test::TempDir dir;
    const std::string path = dir.file("quad" + GetParam());
    const Mesh mesh = quad();
    writeVtkMesh(mesh, path);
    const auto back = readVtkMesh(path);
    ASSERT_EQ(back->triangles.size(), mesh.triangles.size());
    // STL stores triangles without shared vertices; compare corner by corner.
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 expected = mesh.positions[mesh.triangles[t][k]];
            const glm::vec3 got = back->positions[back->triangles[t][k]];
            EXPECT_EQ(got, expected) << "triangle " << t << " corner " << k;
        }
    }
    if (GetParam() == ".stl")
        return;  // no normals or colours in STL
    ASSERT_EQ(back->positions.size(), mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        EXPECT_NEAR(glm::length(back->normals[i] - mesh.normals[i]), 0.0f, 1e-6f) << i;
        ASSERT_EQ(back->colors.size(), mesh.colors.size());
        // 8-bit sRGB in the file: within half a step after decoding.
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(back->colors[i][c], mesh.colors[i][c], 0.01f) << i;
    }
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshWriterRoundTrip, ::testing::Values(".vtp", ".ply", ".stl"),
                         [](const auto& test) { return test.param.substr(1); });

TEST(MeshWriter, UnsupportedExtensionWritesNothing) {
    test::TempDir dir;
    const std::string path = dir.file("quad.off");
    EXPECT_EQ(test::errorMessage([&] { writeVtkMesh(quad(), path); }),
              "MeshWriter: cannot write '" + path +
                  "': unsupported extension '.off' (supported: .vtp, .stl, .ply)");
    EXPECT_TRUE(std::filesystem::is_empty(dir.path()));
}

}  // namespace
}  // namespace strata
