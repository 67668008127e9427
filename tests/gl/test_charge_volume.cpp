// ChargeVolume's compute shader against the double-precision reference
// (algorithm/electrostatics): every voxel, every variant of the shader (cutoff with cell lists or
// not, screened or not), small synthetic molecules and the real hca.pqr.
//
// Tolerance per voxel: sum over the charges within the cutoff of |phi_i| (1e-5 + 1e-5 Å |S'(r_i)|),
// phi_i the term before the cutoff switch S. The shader works in float32: positions relative to
// the grid origin (at most ~70 Å) carry up to 4e-6 Å of rounding, which is at most 5e-6 of a
// distance of 0.8 Å (the smallest radius used); division and exp add a few ulps per term; summing
// N terms in float adds at most N * 6e-8 of the magnitude sum (typically sqrt(N) * 6e-8). Hence
// a bound relative to the terms' sizes, not to the result, which may cancel to near zero. Near
// the cutoff the switch amplifies the distance's rounding by its slope S' (up to 18.75 / cutoff
// per Å), so a term there may be off by its size times S' times that rounding (1e-5 Å allowed).

#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "algorithm/electrostatics.h"
#include "core/network.h"
#include "io/pdb_reader.h"
#include "ports/molecule_port.h"
#include "processors/molecule/charge_volume.h"
#include "render_fixture.h"

namespace strata {
namespace {

constexpr double kRelativeTolerance = 1e-5;
constexpr double kDistanceTolerance = 1e-5;  // Å

// dS/dr of the cutoff switch (algorithm/electrostatics.h).
double switchSlope(double r, double cutoff) {
    const double start = kSwitchStart * cutoff;
    if (cutoff <= 0.0 || r <= start || r >= cutoff)
        return 0.0;
    const double x = (r - start) / (cutoff - start);
    return 30.0 * x * x * (1.0 - x) * (1.0 - x) / (cutoff - start);
}

// Random charges in a box [0, extent]^3 with atom 0 at the origin, so that with a padding of a
// whole number of spacings a voxel sits exactly on an atom centre.
std::shared_ptr<Molecule> randomMolecule(int count, unsigned seed, double extent) {
    std::mt19937 random(seed);
    std::uniform_real_distribution<double> position(0.0, extent), charge(-1.0, 1.0),
        radius(0.8, 2.0);
    auto m = std::make_shared<Molecule>();
    m->name = "random";
    m->hasCharges = true;
    for (int i = 0; i < count; ++i) {
        Atom a;
        a.position = i == 0 ? glm::dvec3(0.0)
                            : glm::dvec3(position(random), position(random), position(random));
        a.charge = charge(random);
        a.radius = radius(random);
        m->atoms.push_back(a);
    }
    m->atoms[1].charge = 0.0;  // uncharged atoms are skipped; the result must not change
    return m;
}

struct Case {
    const char* name;
    double spacing = 1.0;
    double padding = 2.0;
    double debyeLength = 0.0;
    double cutoff = 0.0;
    double dielectric = 78.54;
    const char* unit = "kT/e";
};

class ChargeVolumeGpu : public ::testing::Test {
protected:
    ChargeVolumeGpu() {
        input_ = &network_.emplace<test::MoleculeInput>("in");
        charge_ = &network_.emplace<ChargeVolume>("charge");
        network_.connect("in.molecule", "charge.input");
    }

    // Runs the processor and compares each voxel with the reference; returns the largest
    // error relative to the voxel's tolerance.
    double check(const std::shared_ptr<const Molecule>& molecule, const Case& c) {
        SCOPED_TRACE(c.name);
        input_->set(molecule);
        charge_->property("spacing")->setJson(c.spacing, "test");
        charge_->property("padding")->setJson(c.padding, "test");
        // Screening only where the case asks for it: its Debye length, not an ionic strength.
        charge_->property("ionicStrength")->setJson(0.0, "test");
        charge_->property("debyeLength")->setJson(c.debyeLength, "test");
        charge_->property("cutoff")->setJson(c.cutoff, "test");
        charge_->property("dielectric")->setJson(c.dielectric, "test");
        charge_->property("unit")->setJson(c.unit, "test");
        network_.compile({"charge"}).run();
        const auto volume = static_cast<VolumeOutport*>(charge_->outport("volume"))->getData();
        EXPECT_TRUE(volume);
        if (!volume)
            return 0.0;

        PotentialParameters p;
        p.debyeLength = c.debyeLength;
        p.cutoff = c.cutoff;
        p.dielectric = c.dielectric;
        p.unit = std::string(c.unit) == "V" ? PotentialUnit::Volt : PotentialUnit::KtPerE;
        const PotentialGrid grid = gridAround(molecule->bounds(), c.spacing, c.padding);
        EXPECT_EQ(volume->dimensions, grid.dimensions);
        EXPECT_EQ(volume->origin, grid.origin);
        EXPECT_EQ(volume->spacing, glm::dvec3(c.spacing));
        EXPECT_EQ(volume->format, VoxelFormat::Float32);
        EXPECT_EQ(volume->nonFiniteCount, 0u);
        const std::vector<PointCharge> charges = chargesOf(*molecule, 0.5);
        const std::vector<double> expected = potentialOnGrid(charges, grid, p);
        PotentialParameters unswitched = p;
        unswitched.cutoff = 0.0;
        double worst = 0.0;
        std::size_t index = 0;
        for (int z = 0; z < grid.dimensions.z; ++z) {
            for (int y = 0; y < grid.dimensions.y; ++y) {
                for (int x = 0; x < grid.dimensions.x; ++x, ++index) {
                    const double gpu = volume->value(x, y, z);
                    double tolerance = 1e-30;
                    for (const PointCharge& q : charges) {
                        const double r = glm::distance(grid.position(x, y, z), q.position);
                        if (c.cutoff > 0.0 && r >= c.cutoff)
                            continue;
                        tolerance +=
                            std::abs(pairPotential(q, r, unswitched)) *
                            (kRelativeTolerance + kDistanceTolerance * switchSlope(r, c.cutoff));
                    }
                    const double error = std::abs(gpu - expected[index]);
                    worst = std::max(worst, error / tolerance);
                    if (!(error <= tolerance)) {
                        ADD_FAILURE()
                            << "voxel (" << x << ", " << y << ", " << z << "): gpu " << gpu
                            << ", cpu " << expected[index] << ", tolerance " << tolerance;
                        return worst;
                    }
                }
            }
        }
        const Json stats = charge_->statistics();
        EXPECT_EQ(stats["device"], "gpu");
        EXPECT_TRUE(stats.contains("gpuMilliseconds"));
        return worst;
    }

    Network network_;
    test::MoleculeInput* input_ = nullptr;
    ChargeVolume* charge_ = nullptr;
};

TEST_F(ChargeVolumeGpu, MatchesTheReferenceInEveryVariant) {
    const auto molecule = randomMolecule(60, 11, 14.0);
    const Case cases[] = {
        {"coulomb"},
        {"screened", 1.0, 2.0, 5.0},
        {"cutoff", 1.0, 2.0, 0.0, 6.0},
        {"cutoff screened", 1.0, 2.0, 5.0, 6.0},
        {"cutoff beyond the molecule", 1.0, 2.0, 0.0, 40.0},
        {"tiny cutoff", 0.5, 1.0, 0.0, 0.7},
        {"volts in vacuum, odd spacing", 0.7, 1.4, 0.0, 0.0, 1.0, "V"},
    };
    for (const Case& c : cases) {
        const double worst = check(molecule, c);
        EXPECT_GT(worst, 0.0) << c.name;  // rounding exists: the comparison looked at something
    }
    const Json stats = charge_->statistics();
    EXPECT_EQ(stats["chargedAtoms"], 59);
}

TEST_F(ChargeVolumeGpu, CellListsCoverTheCutoff) {
    // With a cutoff, each voxel visits only 27 cells; atoms just inside the cutoff, in the
    // neighbouring cell, must still count. A line of charges 0.95 cutoffs apart puts partners
    // at every distance from the cell size down.
    auto m = std::make_shared<Molecule>();
    m->name = "line";
    m->hasCharges = true;
    for (int i = 0; i < 12; ++i) {
        Atom a;
        a.position = {4.75 * i, 0.3 * (i % 3), 0.0};
        a.charge = i % 2 ? 1.0 : -0.6;
        a.radius = 1.0;
        m->atoms.push_back(a);
    }
    check(m, {"line", 0.5, 3.0, 0.0, 5.0});
    const Json cells = charge_->statistics()["cells"];
    EXPECT_GT(cells[0].get<int>(), 3);  // the atoms really were binned
}

TEST_F(ChargeVolumeGpu, FiniteOnAnAtomCentre) {
    auto m = randomMolecule(5, 2, 6.0);
    // Padding of two spacings puts voxel (2, 2, 2) on atom 0 at the origin.
    check(m, {"on a centre", 0.5, 1.0});
    const auto volume = static_cast<VolumeOutport*>(charge_->outport("volume"))->getData();
    ASSERT_EQ(glm::dvec3(volume->indexToWorld() * glm::dvec4(2, 2, 2, 1)), glm::dvec3(0.0));
    EXPECT_TRUE(std::isfinite(volume->value(2, 2, 2)));
}

TEST_F(ChargeVolumeGpu, RealChargesOfCarbonicAnhydrase) {
    std::filesystem::path path =
        std::filesystem::path(STRATA_TEST_PROJECT_DATA_DIR) / "hca-bind_hca.pqr";
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        GTEST_SKIP() << path << " not found";
    const auto molecule = readMolecule(path.string()).molecule;
    check(molecule, {"hca", 2.5, 4.0});
    check(molecule, {"hca cutoff", 2.5, 4.0, 7.85, 12.0});
    const auto volume = static_cast<VolumeOutport*>(charge_->outport("volume"))->getData();
    // A protein with charged residues has both signs around it.
    EXPECT_LT(volume->valueRange.x, 0.0);
    EXPECT_GT(volume->valueRange.y, 0.0);
}

}  // namespace
}  // namespace strata
