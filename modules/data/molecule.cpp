#include "molecule.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace strata {
namespace {

struct ElementData {
    std::string_view symbol;
    double covalentRadius;  // Å, Cordero et al. 2008 (C sp3, Mn/Fe/Co low spin)
    std::uint32_t cpkSrgb;  // Jmol's colour, 0xRRGGBB in sRGB
};

// Sorted by symbol for binary search.
constexpr std::array kElements = {
    ElementData{"Ag", 1.45, 0xC0C0C0}, ElementData{"Al", 1.21, 0xBFA6A6},
    ElementData{"Ar", 1.06, 0x80D1E3}, ElementData{"As", 1.19, 0xBD80E3},
    ElementData{"Au", 1.36, 0xFFD123}, ElementData{"B", 0.84, 0xFFB5B5},
    ElementData{"Ba", 2.15, 0x00C900}, ElementData{"Be", 0.96, 0xC2FF00},
    ElementData{"Br", 1.20, 0xA62929}, ElementData{"C", 0.76, 0x909090},
    ElementData{"Ca", 1.76, 0x3DFF00}, ElementData{"Cd", 1.44, 0xFFD98F},
    ElementData{"Cl", 1.02, 0x1FF01F}, ElementData{"Co", 1.26, 0xF090A0},
    ElementData{"Cr", 1.39, 0x8A99C7}, ElementData{"Cs", 2.44, 0x57178F},
    ElementData{"Cu", 1.32, 0xC88033}, ElementData{"D", 0.31, 0xFFFFC0},
    ElementData{"F", 0.57, 0x90E050},  ElementData{"Fe", 1.32, 0xE06633},
    ElementData{"Ga", 1.22, 0xC28F8F}, ElementData{"Ge", 1.20, 0x668F8F},
    ElementData{"H", 0.31, 0xFFFFFF},  ElementData{"He", 0.28, 0xD9FFFF},
    ElementData{"Hg", 1.32, 0xB8B8D0}, ElementData{"I", 1.39, 0x940094},
    ElementData{"K", 2.03, 0x8F40D4},  ElementData{"Kr", 1.16, 0x5CB8D1},
    ElementData{"Li", 1.28, 0xCC80FF}, ElementData{"Mg", 1.41, 0x8AFF00},
    ElementData{"Mn", 1.39, 0x9C7AC7}, ElementData{"N", 0.71, 0x3050F8},
    ElementData{"Na", 1.66, 0xAB5CF2}, ElementData{"Ne", 0.58, 0xB3E3F5},
    ElementData{"Ni", 1.24, 0x50D050}, ElementData{"O", 0.66, 0xFF0D0D},
    ElementData{"P", 1.07, 0xFF8000},  ElementData{"Pb", 1.46, 0x575961},
    ElementData{"Pt", 1.36, 0xD0D0E0}, ElementData{"Rb", 2.20, 0x702EB0},
    ElementData{"S", 1.05, 0xFFFF30},  ElementData{"Sc", 1.70, 0xE6E6E6},
    ElementData{"Se", 1.20, 0xFFA100}, ElementData{"Si", 1.11, 0xF0C8A0},
    ElementData{"Sr", 1.95, 0x00FF00}, ElementData{"Ti", 1.60, 0xBFC2C7},
    ElementData{"V", 1.53, 0xA6A6AB},  ElementData{"Xe", 1.40, 0x429EB0},
    ElementData{"Zn", 1.22, 0x7D80B0},
};
static_assert(std::is_sorted(kElements.begin(), kElements.end(),
                             [](const ElementData& a, const ElementData& b) {
                                 return a.symbol < b.symbol;
                             }),
              "kElements must be sorted by symbol (findElement searches it)");
constexpr std::uint32_t kUnknownCpk = 0xFF1493;

const ElementData* findElement(std::string_view symbol) {
    const auto it =
        std::lower_bound(kElements.begin(), kElements.end(), symbol,
                         [](const ElementData& e, std::string_view s) { return e.symbol < s; });
    return it != kElements.end() && it->symbol == symbol ? &*it : nullptr;
}

float srgbToLinear(std::uint32_t byte) {
    const double c = byte / 255.0;
    return static_cast<float>(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
}

bool isDigit(char c) {
    return std::isdigit(static_cast<unsigned char>(c)) != 0;
}
bool isAlpha(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) != 0;
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && s.front() == ' ')
        s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ')
        s.remove_suffix(1);
    return s;
}

}  // namespace

bool Atom::isWater() const {
    static constexpr std::array<std::string_view, 8> kWaters = {"HOH", "WAT", "H2O",  "DOD",
                                                                "SOL", "TIP", "TIP3", "SPC"};
    return std::find(kWaters.begin(), kWaters.end(), residueName) != kWaters.end();
}

bool SecondaryStructure::contains(const ResidueId& r) const {
    if (r.chain != first.chain)
        return false;
    const auto key = [](const ResidueId& id) { return std::pair(id.number, id.insertionCode); };
    return key(first) <= key(r) && key(r) <= key(last);
}

Bounds Molecule::bounds() const {
    Bounds b;
    for (const auto& a : atoms)
        b.extend(a.position);
    return b;
}

double Molecule::netCharge() const {
    double sum = 0.0;
    for (const auto& a : atoms)
        sum += a.charge;
    return sum;
}

std::size_t Molecule::count(SecondaryStructure::Kind kind) const {
    return static_cast<std::size_t>(std::count_if(structures.begin(), structures.end(),
                                                  [&](const auto& s) { return s.kind == kind; }));
}

bool isKnownElement(std::string_view symbol) {
    return findElement(symbol) != nullptr;
}

double covalentRadius(std::string_view symbol) {
    const ElementData* e = findElement(symbol);
    return e ? e->covalentRadius : kUnknownCovalentRadius;
}

glm::vec3 cpkColor(std::string_view symbol) {
    const ElementData* e = findElement(symbol);
    const std::uint32_t rgb = e ? e->cpkSrgb : kUnknownCpk;
    return {srgbToLinear((rgb >> 16) & 0xFF), srgbToLinear((rgb >> 8) & 0xFF),
            srgbToLinear(rgb & 0xFF)};
}

std::string capitaliseElement(std::string_view symbol) {
    std::string out(trim(symbol));
    for (std::size_t i = 0; i < out.size(); ++i) {
        const auto c = static_cast<unsigned char>(out[i]);
        out[i] = static_cast<char>(i == 0 ? std::toupper(c) : std::tolower(c));
    }
    return out;
}

std::string inferElement(std::string_view nameField, std::string_view residueName,
                         bool fixedColumns) {
    const std::string_view name = trim(nameField);
    if (name.empty())
        return "";
    // "1HB", "2HG1": hydrogens numbered in front (old PDB and some force fields).
    if (isDigit(name.front())) {
        return name.size() > 1 && isAlpha(name[1]) ? capitaliseElement(name.substr(1, 1)) : "";
    }
    if (!isAlpha(name.front()))
        return "";
    // Four-letter names beginning with H are hydrogens ("HD21", "HG12"); no element symbol
    // starting with H (He, Hf, Hg, Ho) has four-letter atom names in biomolecules.
    if (name.size() == 4 && (name.front() == 'H' || name.front() == 'h'))
        return "H";
    if (fixedColumns) {
        const bool startsInColumn13 = nameField.size() >= 2 && nameField[0] != ' ';
        if (startsInColumn13 && isAlpha(nameField[1])) {
            const std::string two = capitaliseElement(nameField.substr(0, 2));
            if (isKnownElement(two))
                return two;
        }
        return capitaliseElement(name.substr(0, 1));
    }
    // Free-format names (PQR): an ion is named after itself ("ZN" in residue "ZN"), while "CA"
    // in an amino acid is an alpha carbon.
    if (name.size() >= 2 && isAlpha(name[1]) && trim(residueName) == name) {
        const std::string two = capitaliseElement(name.substr(0, 2));
        if (isKnownElement(two))
            return two;
    }
    return capitaliseElement(name.substr(0, 1));
}

std::vector<Bond> computeBonds(const std::vector<Atom>& atoms, double tolerance) {
    std::vector<Bond> bonds;
    if (atoms.size() < 2)
        return bonds;
    std::vector<double> radii(atoms.size());
    double maxRadius = 0.0;
    Bounds box;
    for (std::size_t i = 0; i < atoms.size(); ++i) {
        radii[i] = covalentRadius(atoms[i].element);
        maxRadius = std::max(maxRadius, radii[i]);
        box.extend(atoms[i].position);
    }
    constexpr double kMinDistance = 0.4;
    // Cells as large as the longest possible bond, so a partner is always in a neighbouring
    // cell; never so small that 21 bits per axis cannot number them.
    constexpr double kMaxCellsPerAxis = double(1 << 20);
    const double extent = std::max({box.size().x, box.size().y, box.size().z});
    const double cell = std::max(
        {2.0 * maxRadius + std::max(tolerance, 0.0), kMinDistance, extent / kMaxCellsPerAxis});
    // Cell (x, y, z) packed as 21 bits each; coordinates are offset by one so that the
    // neighbour at -1 of cell 0 stays non-negative.
    const auto cellOf = [&](const glm::dvec3& p) {
        return glm::u64vec3(glm::floor((p - box.min) / cell)) + glm::u64vec3(1);
    };
    const auto pack = [](glm::u64vec3 c) { return c.x | (c.y << 21) | (c.z << 42); };

    std::vector<std::uint32_t> order(atoms.size());
    std::vector<std::uint64_t> keys(atoms.size());
    for (std::size_t i = 0; i < atoms.size(); ++i)
        keys[i] = pack(cellOf(atoms[i].position));
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return keys[a] < keys[b]; });
    std::unordered_map<std::uint64_t, std::pair<std::size_t, std::size_t>> cells;
    for (std::size_t k = 0; k < order.size();) {
        std::size_t end = k + 1;
        while (end < order.size() && keys[order[end]] == keys[order[k]])
            ++end;
        cells.emplace(keys[order[k]], std::pair(k, end));
        k = end;
    }

    for (std::uint32_t i = 0; i < atoms.size(); ++i) {
        const glm::u64vec3 c = cellOf(atoms[i].position);
        for (int dz = -1; dz <= 1; ++dz) {
            for (int dy = -1; dy <= 1; ++dy) {
                for (int dx = -1; dx <= 1; ++dx) {
                    const glm::u64vec3 n(c.x + dx, c.y + dy, c.z + dz);
                    const auto it = cells.find(pack(n));
                    if (it == cells.end())
                        continue;
                    for (std::size_t k = it->second.first; k < it->second.second; ++k) {
                        const std::uint32_t j = order[k];
                        if (j <= i)
                            continue;
                        const double d = glm::distance(atoms[i].position, atoms[j].position);
                        if (d > kMinDistance && d <= radii[i] + radii[j] + tolerance) {
                            bonds.push_back({i, j});
                        }
                    }
                }
            }
        }
    }
    std::sort(bonds.begin(), bonds.end(), [](const Bond& x, const Bond& y) {
        return std::pair(x.a, x.b) < std::pair(y.a, y.b);
    });
    return bonds;
}

}  // namespace strata
