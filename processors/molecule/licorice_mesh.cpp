#include "licorice_mesh.h"

#include <cmath>
#include <map>
#include <numbers>

namespace strata {
namespace {

const double kGoldenAngle = std::numbers::pi * (3.0 - std::sqrt(5.0));

struct UnitSphere {
    std::vector<glm::vec3> points;  // unit length; also the normals
    std::vector<glm::uvec3> triangles;
};

// An icosahedron subdivided `levels` times, each triangle into four, with the new vertices
// pushed out onto the sphere: near-uniform triangles, unlike a latitude-longitude sphere.
UnitSphere makeIcosphere(int levels) {
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<glm::dvec3> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                 {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                 {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& v : p)
        v = glm::normalize(v);
    std::vector<glm::uvec3> tris = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<unsigned, unsigned>, unsigned> midpoints;
        const auto midpoint = [&](unsigned a, unsigned b) {
            const auto key = std::minmax(a, b);
            const auto [it, inserted] = midpoints.try_emplace(key, static_cast<unsigned>(p.size()));
            if (inserted)
                p.push_back(glm::normalize(p[a] + p[b]));
            return it->second;
        };
        std::vector<glm::uvec3> next;
        next.reserve(tris.size() * 4);
        for (const auto& tri : tris) {
            const unsigned ab = midpoint(tri.x, tri.y), bc = midpoint(tri.y, tri.z),
                           ca = midpoint(tri.z, tri.x);
            next.push_back({tri.x, ab, ca});
            next.push_back({tri.y, bc, ab});
            next.push_back({tri.z, ca, bc});
            next.push_back({ab, bc, ca});
        }
        tris = std::move(next);
    }
    UnitSphere s;
    for (const auto& v : p)
        s.points.emplace_back(v);
    for (auto tri : tris) {
        // Counter-clockwise seen from outside, whatever the table's order.
        const glm::dvec3 a = p[tri.x], b = p[tri.y], c = p[tri.z];
        if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0.0)
            std::swap(tri.y, tri.z);
        s.triangles.push_back(tri);
    }
    return s;
}

// Two unit vectors completing `axis` to a right-handed frame (u x v = axis).
std::pair<glm::dvec3, glm::dvec3> perpendicularFrame(const glm::dvec3& axis) {
    const glm::dvec3 a = glm::abs(axis);
    const glm::dvec3 helper = a.x <= a.y && a.x <= a.z ? glm::dvec3(1, 0, 0)
                              : a.y <= a.z             ? glm::dvec3(0, 1, 0)
                                                       : glm::dvec3(0, 0, 1);
    const glm::dvec3 u = glm::normalize(glm::cross(axis, helper));
    return {u, glm::cross(axis, u)};
}

}  // namespace

std::size_t LicoriceMesh::sphereTriangles(int subdivisions) {
    return std::size_t(20) << (2 * subdivisions);
}

std::size_t LicoriceMesh::bondTriangles(int sides) {
    // Two halves of 2 triangles per side, and two end disks of one triangle per side.
    return 6 * static_cast<std::size_t>(sides);
}

std::shared_ptr<Mesh> LicoriceMesh::build(const Molecule& molecule,
                                          const LicoriceSettings& settings) {
    const UnitSphere sphere = makeIcosphere(settings.sphereSubdivisions);
    const int sides = settings.sides;
    const float radius = static_cast<float>(settings.radius);
    auto mesh = std::make_shared<Mesh>();
    mesh->positions.reserve(molecule.atoms.size() * sphere.points.size() +
                            molecule.bonds.size() * (6 * sides + 2));
    mesh->triangles.reserve(molecule.atoms.size() * sphere.triangles.size() +
                            molecule.bonds.size() * bondTriangles(sides));
    const auto vertex = [&](const glm::vec3& p, const glm::vec3& n, const glm::vec3& c) {
        mesh->positions.push_back(p);
        mesh->normals.push_back(n);
        mesh->colors.emplace_back(c, 1.0f);
        return static_cast<unsigned>(mesh->positions.size() - 1);
    };

    for (const Atom& atom : molecule.atoms) {
        const glm::vec3 center(atom.position);
        const glm::vec3 color = cpkColor(atom.element);
        const auto base = static_cast<unsigned>(mesh->positions.size());
        for (const auto& n : sphere.points)
            vertex(center + radius * n, n, color);
        for (const auto& tri : sphere.triangles)
            mesh->triangles.push_back(tri + base);
    }

    std::vector<glm::dvec3> ring(static_cast<std::size_t>(sides));  // unit offsets
    for (std::size_t bondIndex = 0; bondIndex < molecule.bonds.size(); ++bondIndex) {
        const Bond& bond = molecule.bonds[bondIndex];
        const Atom& a = molecule.atoms.at(bond.a);
        const Atom& b = molecule.atoms.at(bond.b);
        const glm::dvec3 axis = b.position - a.position;
        const double length = glm::length(axis);
        if (!(length > 1e-9))
            continue;
        const glm::dvec3 d = axis / length;
        const auto [u, v] = perpendicularFrame(d);
        // Each bond's facets start at another angle (golden-angle steps). Otherwise the end
        // disks of bonds meeting at an atom of a planar molecule share rim points on the
        // plane's normal line, and with them whole edges.
        const double phase = kGoldenAngle * static_cast<double>(bondIndex);
        for (int j = 0; j < sides; ++j) {
            const double theta = phase + 2.0 * std::numbers::pi * j / sides;
            ring[j] = std::cos(theta) * u + std::sin(theta) * v;  // counter-clockwise about d
        }
        const glm::dvec3 middle = 0.5 * (a.position + b.position);
        const glm::vec3 colorA = cpkColor(a.element), colorB = cpkColor(b.element);
        // Ring positions are computed once and copied, so the rings of the side, the disks and
        // the colour split coincide bit for bit.
        std::vector<glm::vec3> atA(sides), atMiddle(sides), atB(sides);
        for (int j = 0; j < sides; ++j) {
            const glm::dvec3 offset = settings.radius * ring[j];
            atA[j] = glm::vec3(a.position + offset);
            atMiddle[j] = glm::vec3(middle + offset);
            atB[j] = glm::vec3(b.position + offset);
        }
        const auto side = [&](const std::vector<glm::vec3>& from, const std::vector<glm::vec3>& to,
                              const glm::vec3& color) {
            const auto base = static_cast<unsigned>(mesh->positions.size());
            for (int j = 0; j < sides; ++j)
                vertex(from[j], glm::vec3(ring[j]), color);
            for (int j = 0; j < sides; ++j)
                vertex(to[j], glm::vec3(ring[j]), color);
            const auto n = static_cast<unsigned>(sides);
            for (unsigned j = 0; j < n; ++j) {
                const unsigned j1 = (j + 1) % n;
                mesh->triangles.push_back({base + j, base + j1, base + n + j1});
                mesh->triangles.push_back({base + j, base + n + j1, base + n + j});
            }
        };
        side(atA, atMiddle, colorA);
        side(atMiddle, atB, colorB);
        // End disks: facing -d at atom a, +d at atom b.
        const auto disk = [&](const glm::vec3& center, const std::vector<glm::vec3>& rim,
                              const glm::vec3& normal, const glm::vec3& color, bool facingAxis) {
            const unsigned c = vertex(center, normal, color);
            for (int j = 0; j < sides; ++j)
                vertex(rim[j], normal, color);
            const auto n = static_cast<unsigned>(sides);
            for (unsigned j = 0; j < n; ++j) {
                const unsigned p0 = c + 1 + j, p1 = c + 1 + (j + 1) % n;
                mesh->triangles.push_back(facingAxis ? glm::uvec3(c, p0, p1)
                                                     : glm::uvec3(c, p1, p0));
            }
        };
        disk(glm::vec3(a.position), atA, glm::vec3(-d), colorA, false);
        disk(glm::vec3(b.position), atB, glm::vec3(d), colorB, true);
    }
    return mesh;
}

const ProcessorInfo& LicoriceMesh::processorInfo() {
    static const ProcessorInfo info{
        "LicoriceMesh", "Licorice Mesh", "Molecule",
        "Bonds as cylinders split in two halves coloured by element (CPK), atoms as spheres of "
        "the same radius that cap them; a closed, outward-facing triangle mesh with vertex "
        "colours."};
    return info;
}

LicoriceMesh::LicoriceMesh(std::string identifier)
    : Processor(std::move(identifier)),
      radius_("radius", "Radius", 0.25, 0.01, 2.0, "Å, of the bond cylinders and the atom spheres"),
      sides_("sides", "Sides", 12, 3, 64, "Facets around each bond cylinder"),
      sphereSubdivisions_("sphereSubdivisions", "Sphere subdivisions", 2, 0, 5,
                          "Icosphere levels per atom: 20 * 4^n triangles (0: icosahedron)"),
      input_("input", "The molecule (atoms and bonds)"),
      output_("output", "The licorice mesh with CPK vertex colours, opaque") {
    addProperty(radius_);
    addProperty(sides_);
    addProperty(sphereSubdivisions_);
    addPort(input_);
    addPort(output_);
}

void LicoriceMesh::process() {
    const auto molecule = input_.getData();
    LicoriceSettings settings;
    settings.radius = radius_.get();
    settings.sides = sides_.get();
    settings.sphereSubdivisions = sphereSubdivisions_.get();
    auto mesh = build(*molecule, settings);
    statistics_ = Json::object();
    statistics_["atoms"] = molecule->atoms.size();
    statistics_["bonds"] = molecule->bonds.size();
    statistics_["vertices"] = mesh->positions.size();
    statistics_["triangles"] = mesh->triangles.size();
    output_.setData(std::move(mesh));
}

}  // namespace strata
