#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "data/mesh.h"
#include "data/molecule.h"

namespace strata {

// The electrostatic potential of point charges in a uniform dielectric, with optional
// Debye-Hückel screening, in double precision: the reference the GPU (ChargeVolume) is checked
// against.
//
//   phi(p) = sum_i  K q_i exp(-r_i / lambda) / (eps r_i) * S(|p - x_i|),   r_i = max(|p - x_i|,
//   R_i)
//
// q_i in e, distances in Å, K = e / (4 pi eps0) = 14.3996 V Å (kCoulombVoltAngstrom), eps the
// relative permittivity, lambda the Debye length (infinite when 0: plain Coulomb).
//
// Near a centre: r_i never falls below the atom's radius R_i (its PQR radius, at least
// minimumRadius), so the potential is finite everywhere. Without screening this is exactly the
// potential of each charge spread over a spherical shell of radius R_i: unchanged outside the
// atom, constant inside it.
//
// Cutoff: S = 1 without one; with a cutoff c, S is 1 up to kSwitchStart * c and falls to 0 at c
// along the quintic smootherstep 1 - x^3 (10 - 15 x + 6 x^2), x = (r - 0.9 c) / (0.1 c), so the
// truncated potential stays continuous (with continuous first and second derivatives). What is
// lost is bounded by the terms beyond 0.9 c: |error| <= sum_{|p - x_i| > 0.9 c} K |q_i|
// exp(-|p - x_i|/lambda) / (eps |p - x_i|).
//
// Units: "kT/e" at `temperature` (298.15 K by default: 1 kT/e = 25.69 mV, so K = 560.5 kT/e Å),
// as APBS writes them, or volts.
constexpr double kCoulombVoltAngstrom = 14.399645478;    // e / (4 pi eps0), V Å (CODATA 2018)
constexpr double kBoltzmannOverCharge = 8.617333262e-5;  // k_B / e, V / K
constexpr double kSwitchStart = 0.9;

enum class PotentialUnit { KtPerE, Volt };

struct PointCharge {
    glm::dvec3 position{0.0};  // Å
    double charge = 0.0;       // e
    double radius = 0.0;       // Å, below which the distance is clamped
};

struct PotentialParameters {
    double dielectric = 78.54;   // water at 25 °C
    double debyeLength = 0.0;    // Å; 0: no screening
    double cutoff = 0.0;         // Å; 0: every charge contributes
    double minimumRadius = 0.5;  // Å; atoms with a smaller (or no) radius are clamped here
    PotentialUnit unit = PotentialUnit::KtPerE;
    double temperature = 298.15;  // K, for kT/e
};

// A regular grid: sample (i, j, k) at origin + spacing * (i, j, k), x fastest.
struct PotentialGrid {
    glm::ivec3 dimensions{0};
    glm::dvec3 origin{0.0};
    double spacing = 1.0;
    std::size_t voxelCount() const {
        return std::size_t(dimensions.x) * std::size_t(dimensions.y) * std::size_t(dimensions.z);
    }
    glm::dvec3 position(int i, int j, int k) const {
        return origin + spacing * glm::dvec3(i, j, k);
    }
};

// The grid covering `bounds` plus `padding` on every side, at `spacing`: the first sample at
// bounds.min - padding, and enough samples that the last is at or beyond bounds.max + padding.
PotentialGrid gridAround(const Bounds& bounds, double spacing, double padding);

// The atoms' charges and radii (clamped to minimumRadius).
std::vector<PointCharge> chargesOf(const Molecule& molecule, double minimumRadius);

// The Debye length (Å) of a 1:1 electrolyte of ionic strength `molar` (mol/L) in a medium of
// relative permittivity `dielectric` at `temperature` (K): lambda = sqrt(eps eps0 kB T / (2 NA
// e^2 I)); 7.86 Å at 0.15 M in water (78.54) at 298.15 K. 0 for I = 0 (no screening).
double debyeLengthFor(double molar, double dielectric, double temperature);
// K / eps in the chosen unit: the potential of +1 e at 1 Å, before screening.
double coulombFactor(const PotentialParameters& parameters);
// The cutoff's smooth switch S(r) (1 without cutoff).
double cutoffSwitch(double distance, double cutoff);
// One charge's contribution at distance `distance` (the formula above).
double pairPotential(const PointCharge& charge, double distance,
                     const PotentialParameters& parameters);

double potentialAt(const glm::dvec3& point, const std::vector<PointCharge>& charges,
                   const PotentialParameters& parameters);
// Every grid sample, x fastest. `absoluteSum`, when given, receives sum_i |term_i| per sample:
// the scale that rounding errors of a float32 evaluation are proportional to.
std::vector<double> potentialOnGrid(const std::vector<PointCharge>& charges,
                                    const PotentialGrid& grid,
                                    const PotentialParameters& parameters,
                                    std::vector<double>* absoluteSum = nullptr);

}  // namespace strata
