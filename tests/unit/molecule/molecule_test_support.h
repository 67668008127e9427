#pragma once
// Helpers for the molecule tests: PDB lines in exact columns, the real data sets, a molecule
// source from code, and a watertightness/orientation check for meshes.

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numeric>
#include <string>

#include "../../gl/render_fixture.h"
#include "../io/io_test_support.h"
#include "core/processor.h"
#include "data/mesh.h"
#include "ports/mesh_port.h"
#include "ports/molecule_port.h"

namespace strata::test {

struct PdbAtomLine {
    std::string record = "ATOM";
    int serial = 1;
    std::string name = " CA ";  // the 4-column field, aligned as in the file
    char altLoc = ' ';
    std::string residue = "ALA";
    char chain = 'A';
    int residueNumber = 1;
    char insertion = ' ';
    glm::dvec3 position{0.0};
    double occupancy = 1.0;
    double bFactor = 0.0;
    std::string element = " C";  // columns 77-78; empty leaves the line at column 66
};

// One ATOM/HETATM line in wwPDB columns.
inline std::string pdbLine(const PdbAtomLine& a) {
    char buffer[128];
    std::snprintf(buffer, sizeof buffer, "%-6s%5d %-4s%c%3s %c%4d%c   %8.3f%8.3f%8.3f%6.2f%6.2f",
                  a.record.c_str(), a.serial, a.name.c_str(), a.altLoc, a.residue.c_str(), a.chain,
                  a.residueNumber, a.insertion, a.position.x, a.position.y, a.position.z,
                  a.occupancy, a.bFactor);
    std::string line = buffer;
    if (!a.element.empty())
        line += "          " + a.element;
    return line;
}

// The project's copy in data/ first (so the test always runs in a checkout), else
// ../shared/data/protein/; empty when neither exists.
inline std::filesystem::path proteinFile(const std::string& name) {
    const std::filesystem::path project =
        std::filesystem::path(STRATA_TEST_PROJECT_DATA_DIR) / name;
    std::error_code ec;
    if (std::filesystem::is_regular_file(project, ec))
        return project;
    return sharedFile("protein/" + name);
}

// What a closed, outward-facing mesh must satisfy, counted.
struct SurfaceCheck {
    std::size_t weldedVertices = 0;
    std::size_t edges = 0;                // undirected, after welding
    std::size_t openOrOverusedEdges = 0;  // not used by exactly two triangles
    std::size_t misorientedEdges = 0;     // used twice in the same direction
    std::size_t degenerateTriangles = 0;  // two corners welded together
    std::size_t components = 0;           // pieces connected through edges
    std::size_t inwardComponents = 0;     // signed volume <= 0: wound inside out
    std::size_t inwardNormals = 0;        // vertex normal . face normal <= 0
    long eulerSum = 0;                    // sum over pieces of V - E + F
};

// Welds vertices with bit-identical positions (vertices are duplicated where normals or colours
// change), then checks that every undirected edge belongs to exactly two triangles that use it
// in opposite directions: the surface is closed and consistently wound. Each piece (triangles
// connected through edges; pieces may touch at a vertex) must enclose a positive signed volume
// (counter-clockwise seen from outside) and have the Euler characteristic 2 of a sphere, and
// every vertex normal must point to the same side as the triangles it belongs to.
inline SurfaceCheck checkSurface(const Mesh& mesh) {
    SurfaceCheck check;
    std::map<std::array<float, 3>, std::uint32_t> ids;
    std::vector<std::uint32_t> weld(mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const auto& p = mesh.positions[i];
        weld[i] =
            ids.try_emplace({p.x, p.y, p.z}, static_cast<std::uint32_t>(ids.size())).first->second;
    }
    check.weldedVertices = ids.size();
    std::vector<std::uint32_t> parent(mesh.triangles.size());
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&](std::uint32_t x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    };
    // Directed edge -> (uses, a triangle using it).
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::pair<int, std::uint32_t>> directed;
    std::vector<bool> valid(mesh.triangles.size(), true);
    for (std::uint32_t ti = 0; ti < mesh.triangles.size(); ++ti) {
        const auto& t = mesh.triangles[ti];
        const std::array<std::uint32_t, 3> w = {weld[t.x], weld[t.y], weld[t.z]};
        if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
            ++check.degenerateTriangles;
            valid[ti] = false;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            auto& e = directed[{w[k], w[(k + 1) % 3]}];
            ++e.first;
            e.second = ti;
        }
        const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
        const glm::dvec3 face = glm::cross(b - a, c - a);
        for (std::uint32_t v : {t.x, t.y, t.z}) {
            if (!(glm::dot(face, glm::dvec3(mesh.normals[v])) > 0.0))
                ++check.inwardNormals;
        }
    }
    std::map<std::uint32_t, long> edgesOf;
    for (const auto& [edge, use] : directed) {
        const auto reverse = directed.find({edge.second, edge.first});
        const int back = reverse == directed.end() ? 0 : reverse->second.first;
        if (edge.first < edge.second || back == 0) {
            ++check.edges;
            if (use.first + back != 2)
                ++check.openOrOverusedEdges;
            if (use.first != 1 || back != 1)
                ++check.misorientedEdges;
            if (back > 0)
                parent[find(use.second)] = find(reverse->second.second);
            ++edgesOf[use.second];  // re-keyed to the piece's root below
        }
    }
    // Per piece: signed volume about one of its points (closed surfaces give the same sum about
    // any point, and small coordinates keep it accurate), vertices, edges and faces.
    struct Piece {
        double volume = 0.0;
        glm::dvec3 origin{0.0};
        bool hasOrigin = false;
        std::map<std::uint32_t, bool> vertices;
        long edges = 0, faces = 0;
    };
    std::map<std::uint32_t, Piece> pieces;
    for (std::uint32_t ti = 0; ti < mesh.triangles.size(); ++ti) {
        if (!valid[ti])
            continue;
        const auto& t = mesh.triangles[ti];
        Piece& piece = pieces[find(ti)];
        if (!piece.hasOrigin) {
            piece.origin = glm::dvec3(mesh.positions[t.x]);
            piece.hasOrigin = true;
        }
        const glm::dvec3 a = glm::dvec3(mesh.positions[t.x]) - piece.origin;
        const glm::dvec3 b = glm::dvec3(mesh.positions[t.y]) - piece.origin;
        const glm::dvec3 c = glm::dvec3(mesh.positions[t.z]) - piece.origin;
        piece.volume += glm::dot(a, glm::cross(b, c)) / 6.0;
        for (std::uint32_t v : {t.x, t.y, t.z})
            piece.vertices[weld[v]] = true;
        ++piece.faces;
    }
    for (const auto& [triangle, count] : edgesOf)
        pieces[find(triangle)].edges += count;
    check.components = pieces.size();
    for (const auto& [root, piece] : pieces) {
        if (!(piece.volume > 0.0))
            ++check.inwardComponents;
        check.eulerSum += long(piece.vertices.size()) - piece.edges + piece.faces;
    }
    return check;
}

inline void expectClosedAndOutward(const Mesh& mesh) {
    ASSERT_FALSE(mesh.triangles.empty());
    ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
    const SurfaceCheck c = checkSurface(mesh);
    EXPECT_EQ(c.degenerateTriangles, 0u);
    EXPECT_EQ(c.openOrOverusedEdges, 0u) << "of " << c.edges << " edges";
    EXPECT_EQ(c.misorientedEdges, 0u) << "of " << c.edges << " edges";
    EXPECT_EQ(c.inwardComponents, 0u) << "of " << c.components << " pieces";
    EXPECT_EQ(c.inwardNormals, 0u) << "of " << 3 * mesh.triangles.size() << " corners";
    // Every piece is a topological sphere.
    EXPECT_EQ(c.eulerSum, 2 * long(c.components));
}

}  // namespace strata::test
