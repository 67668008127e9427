// The real carbonic anhydrase II files: 1CA2.pdb and APBS's hca.pqr (copies in data/, so these
// run in every checkout; they fall back to ../shared/data/protein and skip without either).

#include <gtest/gtest.h>

#include "algorithm/ribbon.h"
#include "core/network.h"
#include "io/pdb_reader.h"
#include "molecule_test_support.h"
#include "processors/molecule/molecule_source.h"

namespace strata {
namespace {

TEST(RealProtein, CarbonicAnhydrase1CA2) {
    const auto path = test::proteinFile("1CA2.pdb");
    if (path.empty())
        GTEST_SKIP() << "1CA2.pdb not found";
    const MoleculeReadResult read = readMolecule(path.string());
    const Molecule& m = *read.molecule;
    std::size_t hetero = 0, waters = 0;
    const Atom* zinc = nullptr;
    for (const Atom& a : m.atoms) {
        hetero += a.hetero ? 1 : 0;
        waters += a.isWater() ? 1 : 0;
        if (a.element == "Zn")
            zinc = &a;
    }
    EXPECT_EQ(m.atoms.size() - hetero, 2039u);
    EXPECT_EQ(hetero, 168u);
    EXPECT_EQ(waters, 167u);
    EXPECT_EQ(m.count(SecondaryStructure::Kind::Helix), 7u);
    EXPECT_EQ(m.count(SecondaryStructure::Kind::Sheet), 10u);
    EXPECT_EQ(read.models, 1);
    EXPECT_EQ(read.alternatesDropped, 0u);
    ASSERT_NE(zinc, nullptr);
    EXPECT_TRUE(zinc->hetero);
    EXPECT_EQ(zinc->serial, 2041);
    EXPECT_EQ(zinc->residueNumber, 262);
    EXPECT_EQ(zinc->position, glm::dvec3(-6.788, -1.621, 15.381));
    const Bounds b = m.bounds();
    EXPECT_NEAR(b.min.x, -30.40, 0.005);
    EXPECT_NEAR(b.min.y, -22.23, 0.005);
    EXPECT_NEAR(b.min.z, -10.54, 0.005);
    EXPECT_NEAR(b.max.x, 15.81, 0.005);
    EXPECT_NEAR(b.max.y, 23.18, 0.005);
    EXPECT_NEAR(b.max.z, 44.22, 0.005);
    for (const Atom& a : m.atoms) {
        EXPECT_TRUE(isKnownElement(a.element)) << a.element;
    }

    // The backbone: one piece of 256 residues (4..260, no residue 126); the helix records
    // cover 41 residues (their length column: 6 + 4 + 3 + 4 + 13 + 4 + 7), the strands 59.
    const auto pieces = extractBackbone(m);
    ASSERT_EQ(pieces.size(), 1u);
    EXPECT_EQ(pieces[0].size(), 256u);
    std::size_t helix = 0, sheet = 0, withOxygen = 0;
    for (const auto& r : pieces[0]) {
        helix += r.structure == ResidueStructure::Helix ? 1 : 0;
        sheet += r.structure == ResidueStructure::Sheet ? 1 : 0;
        withOxygen += r.hasOxygen ? 1 : 0;
    }
    EXPECT_EQ(helix, 41u);
    EXPECT_EQ(sheet, 3u + 6u + 5u + 10u + 9u + 10u + 6u + 6u + 2u + 2u);
    EXPECT_EQ(withOxygen, 256u);
}

TEST(RealProtein, MoleculeSourceDropsWatersAndBonds) {
    const auto path = test::proteinFile("1CA2.pdb");
    if (path.empty())
        GTEST_SKIP() << "1CA2.pdb not found";
    Network network;
    auto& source = network.emplace<MoleculeSource>("protein");
    source.property("file")->setJson(path.string(), "test");
    source.property("dropWaters")->setJson(true, "test");
    network.compile({"protein"}).run();
    const auto m = static_cast<MoleculeOutport*>(source.outport("molecule"))->getData();
    ASSERT_TRUE(m);
    EXPECT_EQ(m->atoms.size(), 2040u);  // protein and zinc
    EXPECT_FALSE(m->bonds.empty());
    const Json stats = source.statistics();
    EXPECT_EQ(stats["atoms"], 2040);
    EXPECT_EQ(stats["heteroAtoms"], 1);
    EXPECT_EQ(stats["watersDropped"], 167);
    EXPECT_EQ(stats["helices"], 7);
    EXPECT_EQ(stats["strands"], 10);
    EXPECT_EQ(stats["bonds"], m->bonds.size());
    EXPECT_FALSE(stats.contains("netCharge"));
}

TEST(RealProtein, ApbsChargesOfHca) {
    const auto path = test::proteinFile("hca-bind_hca.pqr");
    if (path.empty())
        GTEST_SKIP() << "hca-bind_hca.pqr not found";
    const auto read = readMolecule(path.string());
    const Molecule& m = *read.molecule;
    EXPECT_TRUE(m.hasCharges);
    ASSERT_EQ(m.atoms.size(), 2482u);
    // Charges have three decimals; 2482 of them sum to +1 within their rounding.
    EXPECT_NEAR(m.netCharge(), 1.0, 1e-9);
    const Atom& zinc = m.atoms.back();
    EXPECT_EQ(zinc.element, "Zn");
    EXPECT_DOUBLE_EQ(zinc.charge, 2.0);
    EXPECT_DOUBLE_EQ(zinc.radius, 1.4);
    double minCharge = 0, maxCharge = 0, minRadius = 10, maxRadius = 0;
    std::size_t hydrogens = 0;
    for (const Atom& a : m.atoms) {
        minCharge = std::min(minCharge, a.charge);
        maxCharge = std::max(maxCharge, a.charge);
        minRadius = std::min(minRadius, a.radius);
        maxRadius = std::max(maxRadius, a.radius);
        hydrogens += a.isHydrogen() ? 1 : 0;
    }
    EXPECT_DOUBLE_EQ(minCharge, -0.65);
    EXPECT_DOUBLE_EQ(maxCharge, 2.0);
    EXPECT_DOUBLE_EQ(minRadius, 0.8);
    EXPECT_DOUBLE_EQ(maxRadius, 2.4);
    EXPECT_GT(hydrogens, 0u);
    const Bounds b = m.bounds();
    EXPECT_NEAR(b.min.x, -30.67, 0.005);
    EXPECT_NEAR(b.max.z, 44.17, 0.005);
    // The same protein as 1CA2, protonated: the same 256 residues along one backbone.
    const auto pieces = extractBackbone(m);
    ASSERT_EQ(pieces.size(), 1u);
    EXPECT_EQ(pieces[0].size(), 256u);
}

}  // namespace
}  // namespace strata
