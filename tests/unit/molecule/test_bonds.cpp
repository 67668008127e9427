// Bonds from covalent radii: small molecules whose bonds are known, the exact threshold, and the
// cell grid against all pairs on a real protein.

#include <gtest/gtest.h>

#include <set>

#include "io/pdb_reader.h"
#include "molecule_test_support.h"

namespace strata {
namespace {

using test::PdbAtomLine;
using test::pdbLine;

struct Spec {
    const char* name;  // 4-column field
    const char* element;
    glm::dvec3 position;
};

std::shared_ptr<Molecule> molecule(const std::vector<Spec>& specs, const char* residue) {
    std::string text;
    int serial = 1;
    for (const Spec& s : specs) {
        PdbAtomLine a;
        a.record = "HETATM";
        a.serial = serial++;
        a.name = s.name;
        a.residue = residue;
        a.element = s.element;
        a.position = s.position;
        text += pdbLine(a) + "\n";
    }
    return parseMolecule(text, MoleculeFormat::Pdb, std::string(residue) + ".pdb").molecule;
}

// Ethanol CH3-CH2-OH with textbook bond lengths: C-C 1.52, C-O 1.44, O-H 0.96, C-H 1.09 Å.
std::shared_ptr<Molecule> ethanol() {
    return molecule({{" C1 ", " C", {0.0, 0.0, 0.0}},
                     {" C2 ", " C", {1.52, 0.0, 0.0}},
                     {" O  ", " O", {2.02, 1.35, 0.0}},
                     {" HO ", " H", {2.98, 1.30, 0.0}},
                     {" H11", " H", {-0.36, 1.03, 0.0}},
                     {" H12", " H", {-0.36, -0.51, 0.89}},
                     {" H13", " H", {-0.36, -0.51, -0.89}},
                     {" H21", " H", {1.88, -0.51, 0.89}},
                     {" H22", " H", {1.88, -0.51, -0.89}}},
                    "EOH");
}

// Benzene: a hexagon of carbons 1.39 Å apart, hydrogens 1.09 Å further out.
std::shared_ptr<Molecule> benzene() {
    std::vector<Spec> specs;
    static const char* carbons[] = {" C1 ", " C2 ", " C3 ", " C4 ", " C5 ", " C6 "};
    static const char* hydrogens[] = {" H1 ", " H2 ", " H3 ", " H4 ", " H5 ", " H6 "};
    for (int i = 0; i < 6; ++i) {
        const double angle = glm::radians(60.0 * i);
        const glm::dvec3 dir(std::cos(angle), std::sin(angle), 0.0);
        specs.push_back({carbons[i], " C", 1.39 * dir});
    }
    for (int i = 0; i < 6; ++i) {
        const double angle = glm::radians(60.0 * i);
        const glm::dvec3 dir(std::cos(angle), std::sin(angle), 0.0);
        specs.push_back({hydrogens[i], " H", 2.48 * dir});
    }
    return molecule(specs, "BNZ");
}

std::set<std::pair<std::string, std::string>> bondNames(const Molecule& m, double tolerance) {
    std::set<std::pair<std::string, std::string>> names;
    for (const Bond& b : computeBonds(m.atoms, tolerance)) {
        names.insert({m.atoms[b.a].name, m.atoms[b.b].name});
    }
    return names;
}

TEST(Bonds, Ethanol) {
    const auto m = ethanol();
    const auto bonds = bondNames(*m, 0.45);
    const std::set<std::pair<std::string, std::string>> expected = {
        {"C1", "C2"},  {"C2", "O"},   {"O", "HO"},   {"C1", "H11"},
        {"C1", "H12"}, {"C1", "H13"}, {"C2", "H21"}, {"C2", "H22"}};
    EXPECT_EQ(bonds, expected);
}

TEST(Bonds, Benzene) {
    const auto m = benzene();
    const auto bonds = computeBonds(m->atoms, 0.45);
    ASSERT_EQ(bonds.size(), 12u);
    std::vector<int> perAtom(m->atoms.size(), 0);
    for (const Bond& b : bonds) {
        EXPECT_LT(b.a, b.b);
        ++perAtom[b.a];
        ++perAtom[b.b];
        const bool hydrogen = m->atoms[b.b].element == "H";
        // C-C in the ring (neighbours only) or C-H of the same index.
        if (hydrogen) {
            EXPECT_EQ(b.b, b.a + 6);
        } else {
            EXPECT_TRUE(b.b == b.a + 1 || (b.a == 0 && b.b == 5)) << b.a << "-" << b.b;
        }
    }
    for (int i = 0; i < 6; ++i)
        EXPECT_EQ(perAtom[i], 3) << "carbon " << i;
    for (int i = 6; i < 12; ++i)
        EXPECT_EQ(perAtom[i], 1) << "hydrogen " << i;
    // Bonds come out sorted.
    EXPECT_TRUE(std::is_sorted(bonds.begin(), bonds.end(), [](const Bond& x, const Bond& y) {
        return std::pair(x.a, x.b) < std::pair(y.a, y.b);
    }));
}

TEST(Bonds, ThresholdIsTheSumOfRadiiPlusTolerance) {
    // Two carbons: the sum of covalent radii is 1.52 Å.
    const auto pair = [](double distance) {
        return molecule({{" C1 ", " C", {0, 0, 0}}, {" C2 ", " C", {distance, 0, 0}}}, "TWO");
    };
    EXPECT_EQ(computeBonds(pair(1.50)->atoms, 0.0).size(), 1u);
    EXPECT_EQ(computeBonds(pair(1.60)->atoms, 0.0).size(), 0u);
    EXPECT_EQ(computeBonds(pair(1.60)->atoms, 0.1).size(), 1u);
    EXPECT_EQ(computeBonds(pair(1.98)->atoms, 0.45).size(), 0u);
    // Overlapping atoms (closer than 0.4 Å) are not bonded.
    EXPECT_EQ(computeBonds(pair(0.3)->atoms, 0.45).size(), 0u);
    // The ethanol C-O bond (1.44 Å) needs more than the radii's 1.42 Å.
    EXPECT_EQ(bondNames(*ethanol(), 0.0).count({"C2", "O"}), 0u);
    EXPECT_EQ(bondNames(*ethanol(), 0.05).count({"C2", "O"}), 1u);
}

TEST(Bonds, FarApartAtomsDoNotNeedAHugeGrid) {
    // Cells are keyed sparsely: atoms 9000 Å apart (a dense grid would have 10^11 cells) cost
    // nothing.
    const auto m = molecule({{" C1 ", " C", {0, 0, 0}},
                             {" C2 ", " C", {1.5, 0, 0}},
                             {" C3 ", " C", {5000, 4000, 6000}},
                             {" C4 ", " C", {5001.5, 4000, 6000}}},
                            "FAR");
    const auto bonds = computeBonds(m->atoms, 0.45);
    ASSERT_EQ(bonds.size(), 2u);
    EXPECT_EQ(bonds[0], (Bond{0, 1}));
    EXPECT_EQ(bonds[1], (Bond{2, 3}));
}

TEST(Bonds, GridFindsExactlyTheBondsOfAllPairsOn1CA2) {
    const auto path = test::proteinFile("1CA2.pdb");
    if (path.empty())
        GTEST_SKIP() << "1CA2.pdb not found";
    const auto m = readMolecule(path.string()).molecule;
    const double tolerance = 0.45;
    const auto grid = computeBonds(m->atoms, tolerance);
    std::vector<Bond> brute;
    for (std::uint32_t i = 0; i < m->atoms.size(); ++i) {
        for (std::uint32_t j = i + 1; j < m->atoms.size(); ++j) {
            const double d = glm::distance(m->atoms[i].position, m->atoms[j].position);
            if (d > 0.4 && d <= covalentRadius(m->atoms[i].element) +
                                    covalentRadius(m->atoms[j].element) + tolerance) {
                brute.push_back({i, j});
            }
        }
    }
    EXPECT_EQ(grid, brute);
    // Every protein atom is bonded to something, and nothing but the zinc has more than four
    // partners: the tolerance neither misses bonds nor invents contacts.
    std::vector<int> degree(m->atoms.size(), 0);
    for (const Bond& b : grid) {
        ++degree[b.a];
        ++degree[b.b];
    }
    for (std::size_t i = 0; i < m->atoms.size(); ++i) {
        const Atom& a = m->atoms[i];
        SCOPED_TRACE(a.name + " " + a.residueName + " " + std::to_string(a.residueNumber));
        if (!a.hetero) {
            EXPECT_GE(degree[i], 1);
        }
        if (a.element != "Zn") {
            EXPECT_LE(degree[i], 4);
        }
    }
    // The zinc binds the three histidines the CONECT records name (serials 732, 753, 930).
    std::set<int> zincPartners;
    for (const Bond& b : grid) {
        if (m->atoms[b.a].element == "Zn")
            zincPartners.insert(m->atoms[b.b].serial);
        if (m->atoms[b.b].element == "Zn")
            zincPartners.insert(m->atoms[b.a].serial);
    }
    for (int serial : {732, 753, 930})
        EXPECT_EQ(zincPartners.count(serial), 1u) << serial;
}

}  // namespace
}  // namespace strata
