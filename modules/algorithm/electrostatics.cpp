#include "electrostatics.h"

#include <algorithm>
#include <cmath>

namespace strata {

PotentialGrid gridAround(const Bounds& bounds, double spacing, double padding) {
    PotentialGrid grid;
    grid.spacing = spacing;
    grid.origin = bounds.min - glm::dvec3(padding);
    const glm::dvec3 extent = bounds.size() + glm::dvec3(2.0 * padding);
    // A relative slack keeps an extent that is a whole number of spacings from gaining a
    // sample through rounding.
    grid.dimensions = glm::ivec3(glm::ceil(extent / spacing - 1e-9)) + glm::ivec3(1);
    return grid;
}

std::vector<PointCharge> chargesOf(const Molecule& molecule, double minimumRadius) {
    std::vector<PointCharge> charges;
    charges.reserve(molecule.atoms.size());
    for (const Atom& a : molecule.atoms) {
        charges.push_back({a.position, a.charge, std::max(a.radius, minimumRadius)});
    }
    return charges;
}

double debyeLengthFor(double molar, double dielectric, double temperature) {
    if (!(molar > 0.0))
        return 0.0;
    // CODATA 2018 exact and recommended values, SI.
    constexpr double kEpsilon0 = 8.8541878128e-12;   // F/m
    constexpr double kBoltzmann = 1.380649e-23;      // J/K
    constexpr double kElementary = 1.602176634e-19;  // C
    constexpr double kAvogadro = 6.02214076e23;      // 1/mol
    const double perCubicMetre = molar * 1000.0;     // mol/m^3
    const double metres = std::sqrt(dielectric * kEpsilon0 * kBoltzmann * temperature /
                                    (2.0 * kAvogadro * kElementary * kElementary * perCubicMetre));
    return metres * 1e10;
}

double coulombFactor(const PotentialParameters& p) {
    const double volts = kCoulombVoltAngstrom / p.dielectric;
    return p.unit == PotentialUnit::Volt ? volts : volts / (kBoltzmannOverCharge * p.temperature);
}

double cutoffSwitch(double distance, double cutoff) {
    if (cutoff <= 0.0)
        return 1.0;
    const double start = kSwitchStart * cutoff;
    if (distance <= start)
        return 1.0;
    if (distance >= cutoff)
        return 0.0;
    const double x = (distance - start) / (cutoff - start);
    return 1.0 - x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
}

double pairPotential(const PointCharge& c, double distance, const PotentialParameters& p) {
    const double s = cutoffSwitch(distance, p.cutoff);
    if (s == 0.0)
        return 0.0;
    const double r = std::max(distance, c.radius);
    double phi = c.charge / r;
    if (p.debyeLength > 0.0)
        phi *= std::exp(-r / p.debyeLength);
    return coulombFactor(p) * phi * s;
}

double potentialAt(const glm::dvec3& point, const std::vector<PointCharge>& charges,
                   const PotentialParameters& parameters) {
    double sum = 0.0;
    for (const PointCharge& c : charges) {
        sum += pairPotential(c, glm::distance(point, c.position), parameters);
    }
    return sum;
}

std::vector<double> potentialOnGrid(const std::vector<PointCharge>& charges,
                                    const PotentialGrid& grid,
                                    const PotentialParameters& parameters,
                                    std::vector<double>* absoluteSum) {
    std::vector<double> values(grid.voxelCount());
    if (absoluteSum)
        absoluteSum->assign(grid.voxelCount(), 0.0);
    std::size_t index = 0;
    for (int k = 0; k < grid.dimensions.z; ++k) {
        for (int j = 0; j < grid.dimensions.y; ++j) {
            for (int i = 0; i < grid.dimensions.x; ++i, ++index) {
                const glm::dvec3 p = grid.position(i, j, k);
                double sum = 0.0, magnitude = 0.0;
                for (const PointCharge& c : charges) {
                    const double term = pairPotential(c, glm::distance(p, c.position), parameters);
                    sum += term;
                    magnitude += std::abs(term);
                }
                values[index] = sum;
                if (absoluteSum)
                    (*absoluteSum)[index] = magnitude;
            }
        }
    }
    return values;
}

}  // namespace strata
