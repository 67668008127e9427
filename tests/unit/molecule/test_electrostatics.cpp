// The double-precision potential reference against closed forms: one charge, clamping inside
// an atom, antisymmetry of a dipole, the cutoff's error bound; and ChargeVolume's CPU path.

#include "algorithm/electrostatics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/network.h"
#include "molecule_test_support.h"
#include "processors/molecule/charge_volume.h"

namespace strata {
namespace {

// Rounding of a sum of a few hundred doubles of similar size, relative to its magnitude.
constexpr double kDoubleTolerance = 1e-12;

TEST(Electrostatics, UnitFactors) {
    PotentialParameters p;
    p.dielectric = 1.0;
    p.unit = PotentialUnit::Volt;
    // e / (4 pi eps0 * 1 Å) with e = 1.602176634e-19 C, eps0 = 8.8541878128e-12 F/m.
    const double volts = 1.602176634e-19 / (4.0 * 3.14159265358979 * 8.8541878128e-12 * 1e-10);
    EXPECT_NEAR(coulombFactor(p), volts, 1e-8 * volts);
    p.unit = PotentialUnit::KtPerE;
    // 1 kT/e at 298.15 K is 25.6926 mV.
    EXPECT_NEAR(coulombFactor(p), volts / 0.0256926, 1e-5 * volts / 0.0256926);
    p.dielectric = 80.0;
    EXPECT_NEAR(coulombFactor(p), volts / 0.0256926 / 80.0, 1e-5 * volts / 0.0256926 / 80.0);
}

TEST(Electrostatics, GridCoversTheBoxPlusPadding) {
    Bounds b;
    b.extend({0, 0, 0});
    b.extend({10, 5, 2.5});
    const PotentialGrid g = gridAround(b, 0.5, 1.0);
    EXPECT_EQ(g.origin, glm::dvec3(-1.0));
    EXPECT_EQ(g.dimensions, glm::ivec3(25, 15, 10));  // 12 / 0.5 + 1, 7 / 0.5 + 1, 4.5 / 0.5 + 1
    EXPECT_EQ(g.position(24, 14, 9), glm::dvec3(11.0, 6.0, 3.5));
    const PotentialGrid h = gridAround(b, 0.7, 0.0);
    EXPECT_EQ(h.dimensions, glm::ivec3(16, 9, 5));  // ceil(10 / 0.7) + 1, ...
    EXPECT_GE(h.position(15, 8, 4).x, 10.0);
}

TEST(Electrostatics, SingleChargeMatchesCoulombOnTheGrid) {
    const PointCharge c{{0.3, -0.2, 0.45}, -1.5, 1.2};
    for (const double debye : {0.0, 7.85}) {
        for (const PotentialUnit unit : {PotentialUnit::KtPerE, PotentialUnit::Volt}) {
            SCOPED_TRACE("debye " + std::to_string(debye));
            PotentialParameters p;
            p.dielectric = 4.0;
            p.debyeLength = debye;
            p.unit = unit;
            const double k = coulombFactor(p);
            Bounds b;
            b.extend(c.position);
            const PotentialGrid grid = gridAround(b, 0.5, 4.0);
            const std::vector<double> phi = potentialOnGrid({c}, grid, p);
            std::size_t index = 0, inside = 0;
            for (int z = 0; z < grid.dimensions.z; ++z) {
                for (int y = 0; y < grid.dimensions.y; ++y) {
                    for (int x = 0; x < grid.dimensions.x; ++x, ++index) {
                        const double r = glm::distance(grid.position(x, y, z), c.position);
                        const double re = std::max(r, c.radius);
                        const double exact =
                            k * c.charge * std::exp(debye > 0 ? -re / debye : 0.0) / re;
                        ASSERT_NEAR(phi[index], exact, kDoubleTolerance * std::abs(exact))
                            << "voxel " << x << " " << y << " " << z;
                        inside += r < c.radius ? 1 : 0;
                    }
                }
            }
            EXPECT_GT(inside, 0u);  // the clamped region was sampled
        }
    }
}

TEST(Electrostatics, FiniteAndConstantInsideAnAtom) {
    PotentialParameters p;
    const PointCharge c{{1, 2, 3}, 2.0, 1.4};
    const double shell = coulombFactor(p) * 2.0 / 1.4;
    EXPECT_DOUBLE_EQ(potentialAt(c.position, {c}, p), shell);
    EXPECT_DOUBLE_EQ(potentialAt(c.position + glm::dvec3(0.7, 0, 0), {c}, p), shell);
    EXPECT_DOUBLE_EQ(potentialAt(c.position + glm::dvec3(0, 1.4, 0), {c}, p), shell);
    EXPECT_LT(potentialAt(c.position + glm::dvec3(0, 0, 1.5), {c}, p), shell);
    // An atom without a radius is clamped at minimumRadius.
    Molecule m;
    m.atoms.resize(1);
    m.atoms[0].charge = 1.0;
    m.atoms[0].radius = 0.0;
    EXPECT_DOUBLE_EQ(chargesOf(m, 0.5).at(0).radius, 0.5);
    EXPECT_TRUE(std::isfinite(potentialAt({0, 0, 0}, chargesOf(m, 0.5), p)));
}

TEST(Electrostatics, OppositeChargesGiveAnAntisymmetricField) {
    // +q at c + d and -q at c - d; the grid is symmetric about c, so sample (i, j, k) and its
    // mirror (n - 1 - i, j, k) see the charges swapped: phi must flip sign exactly.
    const glm::dvec3 center(0.25, -1.0, 2.0);
    const glm::dvec3 d(1.1, 0.0, 0.0);
    const std::vector<PointCharge> dipole = {{center + d, 0.8, 1.5}, {center - d, -0.8, 1.5}};
    PotentialParameters p;
    p.debyeLength = 5.0;
    PotentialGrid grid;
    grid.dimensions = {21, 8, 7};
    grid.spacing = 0.4;
    grid.origin = center - 0.5 * grid.spacing * (glm::dvec3(grid.dimensions) - 1.0);
    std::vector<double> magnitude;
    const std::vector<double> phi = potentialOnGrid(dipole, grid, p, &magnitude);
    double largest = 0.0;
    for (int z = 0; z < grid.dimensions.z; ++z) {
        for (int y = 0; y < grid.dimensions.y; ++y) {
            for (int x = 0; x < grid.dimensions.x; ++x) {
                const auto index = [&](int i) {
                    return std::size_t(i) + std::size_t(grid.dimensions.x) *
                                                (y + std::size_t(grid.dimensions.y) * z);
                };
                const double a = phi[index(x)], b = phi[index(grid.dimensions.x - 1 - x)];
                // Mirrored sample positions differ by rounding, so compare with the terms' size.
                const double tolerance = kDoubleTolerance * magnitude[index(x)];
                largest = std::max(largest, std::abs(a));
                ASSERT_NEAR(a, -b, tolerance) << x << " " << y << " " << z;
                if (2 * x + 1 == grid.dimensions.x) {
                    EXPECT_NEAR(a, 0.0, tolerance);
                }
                if (2 * x + 1 > grid.dimensions.x) {
                    EXPECT_GT(a, 0.0);  // nearer the positive charge
                }
            }
        }
    }
    EXPECT_GT(largest, 1.0);  // kT/e: the field is not trivially zero
}

TEST(Electrostatics, CutoffSwitchIsSmoothAndEndsAtTheCutoff) {
    EXPECT_EQ(cutoffSwitch(5.0, 0.0), 1.0);
    EXPECT_EQ(cutoffSwitch(8.9, 10.0), 1.0);
    EXPECT_EQ(cutoffSwitch(9.0, 10.0), 1.0);
    EXPECT_NEAR(cutoffSwitch(9.5, 10.0), 0.5, 1e-15);
    EXPECT_EQ(cutoffSwitch(10.0, 10.0), 0.0);
    EXPECT_EQ(cutoffSwitch(11.0, 10.0), 0.0);
    // Monotone and continuous: small steps change it little.
    double previous = 1.0;
    for (double r = 9.0; r <= 10.0; r += 1e-3) {
        const double s = cutoffSwitch(r, 10.0);
        EXPECT_LE(s, previous);
        EXPECT_LT(previous - s, 2e-3);  // max slope 1.875 / (0.1 c) = 1.875 per Å
        previous = s;
    }
}

std::vector<PointCharge> randomCharges(int count, unsigned seed, double extent) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> position(0.0, extent), charge(-1.0, 1.0),
        radius(0.8, 2.0);
    std::vector<PointCharge> charges;
    for (int i = 0; i < count; ++i) {
        charges.push_back({{position(random), position(random), position(random)},
                           charge(random),
                           radius(random)});
    }
    return charges;
}

TEST(Electrostatics, CutoffErrorStaysWithinTheBoundOfTheDroppedTerms) {
    const std::vector<PointCharge> charges = randomCharges(120, 7, 20.0);
    Bounds box;
    for (const auto& c : charges)
        box.extend(c.position);
    const PotentialGrid grid = gridAround(box, 1.5, 3.0);
    for (const double debye : {0.0, 6.0}) {
        PotentialParameters exactParams;
        exactParams.debyeLength = debye;
        const std::vector<double> exact = potentialOnGrid(charges, grid, exactParams);
        double previousMax = std::numeric_limits<double>::infinity();
        for (const double cutoff : {4.0, 8.0, 12.0, 20.0}) {
            SCOPED_TRACE("debye " + std::to_string(debye) + ", cutoff " + std::to_string(cutoff));
            PotentialParameters p = exactParams;
            p.cutoff = cutoff;
            const std::vector<double> cut = potentialOnGrid(charges, grid, p);
            PotentialParameters dropped = exactParams;  // every term beyond 0.9 c, at full size
            double maxError = 0.0, maxBound = 0.0;
            std::size_t index = 0;
            for (int z = 0; z < grid.dimensions.z; ++z) {
                for (int y = 0; y < grid.dimensions.y; ++y) {
                    for (int x = 0; x < grid.dimensions.x; ++x, ++index) {
                        const glm::dvec3 point = grid.position(x, y, z);
                        double bound = 0.0;
                        for (const auto& c : charges) {
                            const double r = glm::distance(point, c.position);
                            if (r > kSwitchStart * cutoff)
                                bound += std::abs(pairPotential(c, r, dropped));
                        }
                        const double error = std::abs(cut[index] - exact[index]);
                        ASSERT_LE(error, bound * (1.0 + 1e-12) + 1e-13)
                            << "voxel " << x << " " << y << " " << z;
                        maxError = std::max(maxError, error);
                        maxBound = std::max(maxBound, bound);
                    }
                }
            }
            EXPECT_GT(maxError, 0.0);  // the cutoff did drop something
            // Larger cutoffs drop fewer terms, so the bound shrinks (the error itself need not:
            // dropped terms of opposite sign cancel).
            EXPECT_LT(maxBound, previousMax);
            previousMax = maxBound;
        }
    }
}

TEST(Electrostatics, ACutoffBeyondEveryDistanceChangesNothing) {
    const std::vector<PointCharge> charges = randomCharges(40, 3, 10.0);
    Bounds box;
    for (const auto& c : charges)
        box.extend(c.position);
    const PotentialGrid grid = gridAround(box, 1.0, 2.0);
    PotentialParameters p;
    const std::vector<double> exact = potentialOnGrid(charges, grid, p);
    // The grid's diagonal is below 25 Å, so 0.9 * 30 Å keeps every term whole.
    p.cutoff = 30.0;
    EXPECT_EQ(potentialOnGrid(charges, grid, p), exact);
}

TEST(ChargeVolumeCpu, MatchesTheReferenceAndPlacesTheVolume) {
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    auto& charge = network.emplace<ChargeVolume>("charge");
    network.connect("in.molecule", "charge.input");
    auto molecule = std::make_shared<Molecule>();
    molecule->name = "pair";
    molecule->hasCharges = true;
    molecule->atoms.resize(2);
    molecule->atoms[0].position = {0, 0, 0};
    molecule->atoms[0].charge = 1.0;
    molecule->atoms[0].radius = 1.5;
    molecule->atoms[1].position = {3, 1, 0.5};
    molecule->atoms[1].charge = -0.5;
    molecule->atoms[1].radius = 0.0;  // clamped to minimumRadius
    input.set(molecule);
    charge.property("device")->setJson("cpu", "test");
    charge.property("spacing")->setJson(0.5, "test");
    charge.property("padding")->setJson(2.0, "test");
    charge.property("unit")->setJson("V", "test");
    charge.property("debyeLength")->setJson(8.0, "test");
    network.compile({"charge"}).run();
    const auto volume = static_cast<VolumeOutport*>(charge.outport("volume"))->getData();
    ASSERT_TRUE(volume);
    EXPECT_EQ(volume->format, VoxelFormat::Float32);
    EXPECT_EQ(volume->components, 1);
    EXPECT_EQ(volume->origin, glm::dvec3(-2.0, -2.0, -2.0));
    EXPECT_EQ(volume->spacing, glm::dvec3(0.5));
    EXPECT_EQ(volume->dimensions, glm::ivec3(15, 11, 10));
    PotentialParameters p;
    p.unit = PotentialUnit::Volt;
    p.debyeLength = 8.0;
    const auto charges = chargesOf(*molecule, 0.5);
    for (int z = 0; z < volume->dimensions.z; ++z) {
        for (int y = 0; y < volume->dimensions.y; ++y) {
            for (int x = 0; x < volume->dimensions.x; ++x) {
                const glm::dvec3 world =
                    glm::dvec3(volume->indexToWorld() * glm::dvec4(x, y, z, 1));
                double expected = 0.0, magnitude = 0.0;
                for (const auto& c : charges) {
                    const double term = pairPotential(c, glm::distance(world, c.position), p);
                    expected += term;
                    magnitude += std::abs(term);
                }
                // float32 storage of a double result (half an ulp), plus rounding of the sample
                // position, which indexToWorld and the grid compute in different orders.
                ASSERT_NEAR(volume->value(x, y, z), expected,
                            6e-8 * std::abs(expected) + 1e-12 * magnitude)
                    << x << " " << y << " " << z;
            }
        }
    }
    EXPECT_EQ(charge.statistics()["chargedAtoms"], 2);
    EXPECT_EQ(charge.statistics()["device"], "cpu");
}

TEST(ChargeVolumeCpu, RefusesMoleculesWithoutChargesAndHugeGrids) {
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    auto& charge = network.emplace<ChargeVolume>("charge");
    network.connect("in.molecule", "charge.input");
    auto molecule = std::make_shared<Molecule>();
    molecule->name = "protein.pdb";
    molecule->atoms.resize(2);
    molecule->atoms[1].position = {100, 100, 100};
    input.set(molecule);
    EXPECT_EQ(
        test::errorMessage([&] { network.compile({"charge"}).run(); }),
        "processor 'charge' (ChargeVolume) failed: ChargeVolume: molecule 'protein.pdb' has no "
        "charges (read a PQR file; PDB files carry none)");
    auto charged = std::make_shared<Molecule>(*molecule);
    charged->hasCharges = true;
    input.set(charged);
    charge.property("spacing")->setJson(0.1, "test");
    EXPECT_EQ(
        test::errorMessage([&] { network.compile({"charge"}).run(); }),
        "processor 'charge' (ChargeVolume) failed: ChargeVolume: a grid of 1101 x 1101 x 1101 "
        "voxels (spacing 0.1 Å, padding 5 Å) exceeds the limit of 16777216 voxels; increase "
        "the spacing");
}

// The Debye length of a 1:1 salt against the closed form sqrt(eps eps0 kB T / (2 NA e^2 I)),
// evaluated independently (CODATA 2018 constants): 7.8566 Å at 0.15 M in water at 25 °C, and
// it scales as 1 / sqrt(I) and sqrt(eps T).
TEST(Electrostatics, DebyeLengthOfTheIonicStrength) {
    EXPECT_NEAR(debyeLengthFor(0.15, 78.54, 298.15), 7.856559236, 1e-8);
    EXPECT_NEAR(debyeLengthFor(0.01, 78.54, 298.15), 30.428323080, 1e-7);
    EXPECT_NEAR(debyeLengthFor(0.15, 4 * 78.54, 298.15), 2 * 7.856559236, 2e-8);
    EXPECT_EQ(debyeLengthFor(0.0, 78.54, 298.15), 0.0);
}

// A processor with one charge (or a pair) fed to ChargeVolume's CPU path at the default ionic
// strength, 0.15 M.
struct ScreenedCase {
    const char* name;
    std::vector<std::pair<glm::dvec3, double>> charges;  // position (Å), charge (e)
};

class ScreenedPotential : public ::testing::TestWithParam<ScreenedCase> {};

// Every voxel against the closed form of screened point charges,
//   phi = sum_i 14.399645 / 78.54 * q_i exp(-r_i / 7.856559) / r_i   (V, r_i in Å),
// written out here rather than taken from pairPotential. Voxels within an atom's radius (1 Å)
// of a charge are clamped by design and skipped. Tolerance: float32 storage of the volume (6e-8
// relative to the terms' size).
TEST_P(ScreenedPotential, MatchesTheClosedFormAtTheDefaultIonicStrength) {
    const ScreenedCase& c = GetParam();
    Network network;
    auto& input = network.emplace<test::MoleculeInput>("in");
    auto& charge = network.emplace<ChargeVolume>("charge");
    network.connect("in.molecule", "charge.input");
    auto molecule = std::make_shared<Molecule>();
    molecule->name = c.name;
    molecule->hasCharges = true;
    for (const auto& [position, q] : c.charges) {
        Atom a;
        a.position = position;
        a.charge = q;
        a.radius = 1.0;
        molecule->atoms.push_back(a);
    }
    input.set(molecule);
    charge.property("device")->setJson("cpu", "test");
    charge.property("spacing")->setJson(0.5, "test");
    charge.property("padding")->setJson(6.0, "test");
    charge.property("unit")->setJson("V", "test");
    network.compile({"charge"}).run();
    EXPECT_NEAR(charge.statistics()["debyeLength"].get<double>(), 7.856559236, 1e-8);
    const auto volume = static_cast<VolumeOutport*>(charge.outport("volume"))->getData();
    ASSERT_TRUE(volume);
    const double k = 14.399645478 / 78.54, lambda = 7.856559236;
    int checked = 0;
    for (int z = 0; z < volume->dimensions.z; ++z) {
        for (int y = 0; y < volume->dimensions.y; ++y) {
            for (int x = 0; x < volume->dimensions.x; ++x) {
                const glm::dvec3 p = glm::dvec3(volume->indexToWorld() * glm::dvec4(x, y, z, 1));
                double expected = 0.0, magnitude = 0.0;
                bool inside = false;
                for (const auto& [position, q] : c.charges) {
                    const double r = glm::distance(p, position);
                    inside = inside || r < 1.0;
                    expected += k * q * std::exp(-r / lambda) / r;
                    magnitude += std::abs(k * q * std::exp(-r / lambda) / r);
                }
                if (inside)
                    continue;
                ++checked;
                ASSERT_NEAR(volume->value(x, y, z), expected, 6e-8 * magnitude + 1e-12)
                    << c.name << " voxel " << x << " " << y << " " << z;
            }
        }
    }
    EXPECT_GT(checked, 1000);
}

INSTANTIATE_TEST_SUITE_P(Charges, ScreenedPotential,
                         ::testing::Values(ScreenedCase{"point", {{{0.0, 0.0, 0.0}, 1.0}}},
                                           ScreenedCase{
                                               "opposite_pair",
                                               {{{-2.0, 0.0, 0.0}, 1.0}, {{2.0, 0.0, 0.0}, -1.0}}}),
                         [](const auto& row) { return std::string(row.param.name); });

// The opposite pair's screened potential vanishes on its mid-plane and is antisymmetric across
// it; the screening makes it fall off faster than the unscreened dipole (exp(-r / 7.86 Å)).
TEST(Electrostatics, ScreenedOppositePairIsAntisymmetricAndShorterRanged) {
    const std::vector<PointCharge> pair = {{{-2.0, 0.0, 0.0}, 1.0, 1.0},
                                           {{2.0, 0.0, 0.0}, -1.0, 1.0}};
    PotentialParameters screened;
    screened.debyeLength = debyeLengthFor(0.15, screened.dielectric, screened.temperature);
    const PotentialParameters plain;
    for (const glm::dvec3 p :
         {glm::dvec3(3.0, 1.0, 0.5), glm::dvec3(7.0, -2.0, 4.0), glm::dvec3(0.5, 6.0, -3.0)}) {
        const glm::dvec3 mirrored(-p.x, p.y, p.z);
        const double a = potentialAt(p, pair, screened);
        EXPECT_NEAR(a, -potentialAt(mirrored, pair, screened), kDoubleTolerance * std::abs(a));
        EXPECT_NEAR(potentialAt({0.0, p.y, p.z}, pair, screened), 0.0, 1e-15);
        EXPECT_LT(std::abs(a), std::abs(potentialAt(p, pair, plain)));
    }
}

}  // namespace
}  // namespace strata
