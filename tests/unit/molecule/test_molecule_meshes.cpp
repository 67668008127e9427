// Licorice and ribbon meshes: closed (every edge shared by exactly two oppositely wound
// triangles), outward normals, the right shapes, sizes and colours; the ribbon's spline and
// peptide-plane orientation.

#include <gtest/gtest.h>

#include "algorithm/ribbon.h"
#include "core/network.h"
#include "io/pdb_reader.h"
#include "molecule_test_support.h"
#include "processors/molecule/licorice_mesh.h"
#include "processors/molecule/ribbon_mesh.h"

namespace strata {
namespace {

using test::expectClosedAndOutward;

Atom atom(const std::string& name, const std::string& element, glm::dvec3 position, int residue = 1,
          char chain = 'A') {
    Atom a;
    a.name = name;
    a.element = element;
    a.position = position;
    a.residueNumber = residue;
    a.chain = chain;
    a.residueName = "ALA";
    return a;
}

std::shared_ptr<Molecule> benzene() {
    auto m = std::make_shared<Molecule>();
    for (int i = 0; i < 6; ++i) {
        const double angle = glm::radians(60.0 * i);
        m->atoms.push_back(
            atom("C", "C", 1.39 * glm::dvec3(std::cos(angle), std::sin(angle), 0.0)));
    }
    for (int i = 0; i < 6; ++i) {
        const double angle = glm::radians(60.0 * i);
        m->atoms.push_back(
            atom("H", "H", 2.48 * glm::dvec3(std::cos(angle), std::sin(angle), 0.0)));
    }
    m->bonds = computeBonds(m->atoms, 0.45);
    return m;
}

std::shared_ptr<const Molecule> protein(bool dropWaters = true) {
    const auto path = test::proteinFile("1CA2.pdb");
    if (path.empty())
        return nullptr;
    MoleculeReadOptions options;
    options.dropWaters = dropWaters;
    auto m = readMolecule(path.string(), options).molecule;
    m->bonds = computeBonds(m->atoms, 0.45);
    return m;
}

TEST(LicoriceMesh, BenzeneIsClosedAndOutward) {
    const auto m = benzene();
    for (const auto& [sides, levels] : {std::pair{3, 0}, std::pair{7, 1}, std::pair{12, 2}}) {
        SCOPED_TRACE(std::to_string(sides) + " sides, " + std::to_string(levels) + " levels");
        LicoriceSettings s;
        s.sides = sides;
        s.sphereSubdivisions = levels;
        const auto mesh = LicoriceMesh::build(*m, s);
        mesh->validate("test");
        expectClosedAndOutward(*mesh);
        EXPECT_EQ(mesh->triangles.size(), 12 * LicoriceMesh::sphereTriangles(levels) +
                                              12 * LicoriceMesh::bondTriangles(sides));
        EXPECT_EQ(test::checkSurface(*mesh).components, 12u + 12u);  // spheres and bond tubes
        EXPECT_EQ(mesh->colors.size(), mesh->positions.size());
        EXPECT_TRUE(mesh->isOpaque());
    }
    EXPECT_EQ(LicoriceMesh::sphereTriangles(2), 320u);
}

TEST(LicoriceMesh, SpheresAndCylindersHaveTheRadius) {
    auto m = std::make_shared<Molecule>();
    m->atoms = {atom("C", "C", {1, 2, 3}), atom("O", "O", {1, 2, 4.43})};
    m->bonds = {{0, 1}};
    LicoriceSettings s;
    s.radius = 0.3;
    const auto mesh = LicoriceMesh::build(*m, s);
    for (std::size_t i = 0; i < mesh->positions.size(); ++i) {
        const glm::dvec3 p(mesh->positions[i]);
        const double t = (p.z - 3.0) / 1.43;  // along the bond, 0 at C, 1 at O
        const double radial = glm::length(glm::dvec2(p.x - 1.0, p.y - 2.0));
        const bool onSphere = std::abs(glm::distance(p, glm::dvec3(1, 2, 3)) - 0.3) < 1e-5 ||
                              std::abs(glm::distance(p, glm::dvec3(1, 2, 4.43)) - 0.3) < 1e-5;
        const bool onTube = std::abs(radial - 0.3) < 1e-5 && t > -1e-6 && t < 1 + 1e-6;
        const bool onDisk = radial < 0.3 + 1e-5 && (std::abs(t) < 1e-6 || std::abs(t - 1) < 1e-6);
        EXPECT_TRUE(onSphere || onTube || onDisk) << "vertex " << i;
        // Each half has its atom's colour: carbon up to the middle, oxygen beyond.
        const glm::vec3 c(mesh->colors[i]);
        if (c == cpkColor("O")) {
            EXPECT_GE(t, 0.5 - 0.3 / 1.43 - 1e-6) << "vertex " << i;
            if (!onSphere) {
                EXPECT_GE(t, 0.5 - 1e-6);
            }
        } else {
            EXPECT_EQ(c, cpkColor("C"));
            if (!onSphere) {
                EXPECT_LE(t, 0.5 + 1e-6);
            }
        }
    }
}

TEST(LicoriceMesh, ProteinIsClosedAndOutward) {
    const auto m = protein();
    if (!m)
        GTEST_SKIP() << "1CA2.pdb not found";
    LicoriceSettings s;
    s.sides = 6;
    s.sphereSubdivisions = 1;
    const auto mesh = LicoriceMesh::build(*m, s);
    expectClosedAndOutward(*mesh);
    EXPECT_EQ(mesh->triangles.size(), m->atoms.size() * LicoriceMesh::sphereTriangles(1) +
                                          m->bonds.size() * LicoriceMesh::bondTriangles(6));
}

TEST(LicoriceMesh, ProcessorReportsItsMesh) {
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    auto& licorice = network.emplace<LicoriceMesh>("licorice");
    network.connect("in.molecule", "licorice.input");
    input.set(benzene());
    licorice.property("sides")->setJson(5, "test");
    licorice.property("sphereSubdivisions")->setJson(0, "test");
    network.compile({"licorice"}).run();
    const auto mesh = static_cast<MeshOutport*>(licorice.outport("output"))->getData();
    ASSERT_TRUE(mesh);
    EXPECT_EQ(mesh->triangles.size(), 12u * 20u + 12u * 30u);
    EXPECT_EQ(licorice.statistics()["triangles"], mesh->triangles.size());
    EXPECT_EQ(licorice.statistics()["bonds"], 12);
}

TEST(Ribbon, UniformBSpline) {
    const glm::dvec3 p0(0, 0, 0), p1(1, 2, 0), p2(3, 1, 1), p3(4, 4, 2);
    const auto near = [](const glm::dvec3& a, const glm::dvec3& b) {
        return glm::distance(a, b) < 1e-14;
    };
    EXPECT_TRUE(near(uniformBSpline(p0, p1, p2, p3, 0.0), (p0 + 4.0 * p1 + p2) / 6.0));
    EXPECT_TRUE(near(uniformBSpline(p0, p1, p2, p3, 1.0), (p1 + 4.0 * p2 + p3) / 6.0));
    EXPECT_TRUE(near(uniformBSplineTangent(p0, p1, p2, p3, 0.0), 0.5 * (p2 - p0)));
    EXPECT_TRUE(near(uniformBSplineTangent(p0, p1, p2, p3, 1.0), 0.5 * (p3 - p1)));
    // The weights sum to one (a constant polygon gives a point) and reproduce straight lines.
    EXPECT_TRUE(near(uniformBSpline(p2, p2, p2, p2, 0.3), p2));
    const glm::dvec3 step(1.0, -2.0, 0.5);
    EXPECT_TRUE(near(uniformBSpline(p0, p0 + step, p0 + 2.0 * step, p0 + 3.0 * step, 0.25),
                     p0 + 1.25 * step));
    // A mirrored phantom point makes the curve start at the first control point.
    EXPECT_TRUE(near(uniformBSpline(2.0 * p1 - p2, p1, p2, p3, 0.0), p1));
    // The derivative is the derivative: central differences agree.
    const double t = 0.37, h = 1e-6;
    const glm::dvec3 numeric =
        (uniformBSpline(p0, p1, p2, p3, t + h) - uniformBSpline(p0, p1, p2, p3, t - h)) / (2 * h);
    EXPECT_NEAR(glm::distance(numeric, uniformBSplineTangent(p0, p1, p2, p3, t)), 0.0, 1e-8);
}

// A pleated strand: alpha carbons zig-zag, carbonyl oxygens point alternately up and down.
std::vector<BackboneResidue> pleatedStrand(int n) {
    std::vector<BackboneResidue> r(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
        r[i].id = {'A', i + 1, ' '};
        r[i].alpha = {3.3 * i, i % 2 ? 0.9 : -0.9, 0.0};
        r[i].hasOxygen = true;
        r[i].oxygen = r[i].alpha + glm::dvec3(0.8, 0.0, i % 2 ? -1.0 : 1.0);
    }
    return r;
}

TEST(Ribbon, PeptideOrientationsDoNotFlip) {
    const auto r = pleatedStrand(9);
    const auto d = peptideOrientations(r);
    ASSERT_EQ(d.size(), r.size());
    int flips = 0;
    for (std::size_t i = 0; i + 1 < r.size(); ++i) {
        const glm::dvec3 a = r[i + 1].alpha - r[i].alpha, b = r[i].oxygen - r[i].alpha;
        const glm::dvec3 raw = glm::normalize(glm::cross(glm::cross(a, b), a));
        // Each vector is its peptide plane's, up to sign, perpendicular to the CA-CA step.
        EXPECT_NEAR(std::abs(glm::dot(d[i], raw)), 1.0, 1e-12) << i;
        EXPECT_NEAR(glm::dot(d[i], a), 0.0, 1e-12) << i;
        flips += glm::dot(d[i], raw) < 0.0 ? 1 : 0;
        if (i > 0) {
            EXPECT_GT(glm::dot(d[i], d[i - 1]), 0.0) << i;
        }
    }
    EXPECT_EQ(flips, 4);  // every second plane was turned round
    EXPECT_EQ(d.back(), d[d.size() - 2]);
}

// A straight backbone along x (alpha carbons 3.8 Å apart) whose oxygens all point to +y, with
// the given secondary structure per residue ('H', 'E' or '-').
std::shared_ptr<Molecule> straightBackbone(const std::string& structure) {
    auto m = std::make_shared<Molecule>();
    for (std::size_t i = 0; i < structure.size(); ++i) {
        const int number = static_cast<int>(i) + 1;
        m->atoms.push_back(atom("N", "N", {3.8 * i - 1.0, -0.5, 0.0}, number));
        m->atoms.push_back(atom("CA", "C", {3.8 * i, 0.0, 0.0}, number));
        m->atoms.push_back(atom("O", "O", {3.8 * i + 1.0, 1.2, 0.0}, number));
    }
    for (std::size_t i = 0; i < structure.size();) {
        const char kind = structure[i];
        std::size_t end = i;
        while (end < structure.size() && structure[end] == kind)
            ++end;
        if (kind != '-') {
            SecondaryStructure s;
            s.kind =
                kind == 'H' ? SecondaryStructure::Kind::Helix : SecondaryStructure::Kind::Sheet;
            s.first = {'A', static_cast<int>(i) + 1, ' '};
            s.last = {'A', static_cast<int>(end), ' '};
            m->structures.push_back(s);
        }
        i = end;
    }
    return m;
}

TEST(Ribbon, CrossSectionsHaveTheirWidthAndThickness) {
    RibbonSettings s;
    s.helixWidth = 2.4;
    s.sheetWidth = 1.6;
    s.thickness = 0.5;
    s.coilRadius = 0.25;
    struct Case {
        const char* structure;
        double halfY, halfZ;
    };
    const Case cases[] = {
        {"HHHHHH", 1.2, 0.25},
        {"------", 0.25, 0.25},
        {"EEEEEE", 0.5 * 1.5 * 1.6, 0.25},  // the arrowhead is the widest part
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.structure);
        const auto mesh = buildRibbon(*straightBackbone(c.structure), s);
        const Bounds b = mesh->bounds();
        EXPECT_NEAR(b.max.y, c.halfY, 1e-6);
        EXPECT_NEAR(b.min.y, -c.halfY, 1e-6);
        EXPECT_NEAR(b.max.z, c.halfZ, 1e-6);
        EXPECT_NEAR(b.min.z, -c.halfZ, 1e-6);
        EXPECT_NEAR(b.min.x, 0.0, 1e-6);
        EXPECT_NEAR(b.max.x, 3.8 * 5, 1e-5);
        expectClosedAndOutward(*mesh);
    }
    s.arrows = false;
    const Bounds flat = buildRibbon(*straightBackbone("EEEEEE"), s)->bounds();
    EXPECT_NEAR(flat.max.y, 0.8, 1e-6);
}

TEST(Ribbon, ColoursFollowTheStructureOrTheChain) {
    RibbonSettings s;
    const auto mesh = buildRibbon(*straightBackbone("--HHHH--EEE-"), s);
    std::size_t helix = 0, sheet = 0, coil = 0;
    for (std::size_t i = 0; i < mesh->positions.size(); ++i) {
        const glm::vec3 c(mesh->colors[i]);
        const double residue = mesh->positions[i].x / 3.8;  // 0-based residue position
        if (c == s.helixColor) {
            ++helix;
            EXPECT_GT(residue, 1.5 - 1e-3);
            EXPECT_LT(residue, 5.5 + 1e-3);
        } else if (c == s.sheetColor) {
            ++sheet;
            EXPECT_GT(residue, 7.5 - 1e-3);
            EXPECT_LT(residue, 10.5 + 1e-3);
        } else {
            EXPECT_EQ(c, s.coilColor);
            ++coil;
        }
    }
    EXPECT_GT(helix, 0u);
    EXPECT_GT(sheet, 0u);
    EXPECT_GT(coil, 0u);
    s.colorBy = RibbonSettings::ColorBy::Chain;
    const auto byChain = buildRibbon(*straightBackbone("--HHHH--EEE-"), s);
    for (const auto& c : byChain->colors)
        EXPECT_EQ(glm::vec3(c), chainColor(0));
}

TEST(Ribbon, BackboneSplitsAtChainsAndGaps) {
    auto m = std::make_shared<Molecule>();
    // Chain A: residues 1-3 contiguous, then a 10 Å gap, residues 4-5; chain B: 1 residue
    // (dropped: no spline through one point); a calcium ion named CA is not an alpha carbon.
    const double xs[] = {0.0, 3.8, 7.6, 17.6, 21.4};
    for (int i = 0; i < 5; ++i)
        m->atoms.push_back(atom("CA", "C", {xs[i], 0, 0}, i + 1, 'A'));
    m->atoms.push_back(atom("CA", "C", {0, 10, 0}, 1, 'B'));
    Atom calcium = atom("CA", "Ca", {3.8, 10, 0}, 2, 'B');
    calcium.hetero = true;
    m->atoms.push_back(calcium);
    const auto pieces = extractBackbone(*m);
    ASSERT_EQ(pieces.size(), 2u);
    EXPECT_EQ(pieces[0].size(), 3u);
    EXPECT_EQ(pieces[1].size(), 2u);
    EXPECT_EQ(pieces[1][0].id, (ResidueId{'A', 4, ' '}));
    EXPECT_FALSE(pieces[0][0].hasOxygen);
    const auto mesh = buildRibbon(*m, RibbonSettings{});
    expectClosedAndOutward(*mesh);
    EXPECT_EQ(test::checkSurface(*mesh).components, 2u);
}

TEST(Ribbon, ProteinIsClosedAndOutward) {
    const auto m = protein();
    if (!m)
        GTEST_SKIP() << "1CA2.pdb not found";
    struct Case {
        int segments, sides;
        bool arrows;
    };
    // From 4 segments and 8 sides up; coarser tessellations can turn single facets inside out
    // where the frame twists fast (docs/molecules.md has the counts).
    for (const Case& c : {Case{8, 12, true}, Case{4, 8, true}, Case{3, 12, false},
                          Case{2, 12, true}, Case{16, 24, true}}) {
        SCOPED_TRACE(std::to_string(c.segments) + " segments, " + std::to_string(c.sides) +
                     " sides");
        RibbonSettings s;
        s.segmentsPerResidue = c.segments;
        s.profileSides = c.sides;
        s.arrows = c.arrows;
        const auto mesh = buildRibbon(*m, s);
        mesh->validate("test");
        expectClosedAndOutward(*mesh);
        EXPECT_EQ(test::checkSurface(*mesh).components, extractBackbone(*m).size());
    }
}

TEST(Ribbon, PassesWithinOneAngstromOfTheAlphaCarbons) {
    // At residue i the B-spline sits at (CA[i-1] + 4 CA[i] + CA[i+1]) / 6 (UniformBSpline
    // above): (CA[i-1] - 2 CA[i] + CA[i+1]) / 6 beside the alpha carbon. On 1CA2 that stays
    // below 1 Å (helices: 0.88 Å on average, the tightest turns).
    const auto m = protein();
    if (!m) {
        GTEST_SKIP() << "1CA2.pdb not found";
    }
    const auto piece = extractBackbone(*m).at(0);
    double helixSum = 0.0, largest = 0.0;
    int helices = 0;
    for (std::size_t i = 1; i + 1 < piece.size(); ++i) {
        const double offset =
            glm::length(piece[i - 1].alpha - 2.0 * piece[i].alpha + piece[i + 1].alpha) / 6.0;
        largest = std::max(largest, offset);
        if (piece[i].structure == ResidueStructure::Helix) {
            helixSum += offset;
            ++helices;
        }
    }
    EXPECT_LT(largest, 1.0);
    EXPECT_NEAR(helixSum / helices, 0.88, 0.01);
}

TEST(RibbonMesh, RefusesAMoleculeWithoutBackbone) {
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    network.emplace<RibbonMesh>("ribbon");
    network.connect("in.molecule", "ribbon.input");
    auto m = std::make_shared<Molecule>();
    m->name = "water.pdb";
    m->atoms.push_back(atom("O", "O", {0, 0, 0}));
    input.set(m);
    EXPECT_EQ(test::errorMessage([&] { network.compile({"ribbon"}).run(); }),
              "processor 'ribbon' (RibbonMesh) failed: RibbonMesh: molecule 'water.pdb' has no "
              "backbone (no two consecutive residues with an alpha carbon 'CA')");
}

}  // namespace
}  // namespace strata
