#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "mesh.h"

namespace strata {

// One atom as a PDB or PQR file describes it. Positions are in Ångström.
struct Atom {
    glm::dvec3 position{0.0};
    std::string name;         // "CA", "OD1", "ZN" (trimmed)
    std::string element;      // "C", "Zn": capitalised symbol, from the file or inferred
    std::string residueName;  // "HIS", "HOH"
    int residueNumber = 0;
    char insertionCode = ' ';
    char chain = ' ';
    char alternateLocation = ' ';  // of the record that was kept
    int serial = 0;
    bool hetero = false;     // HETATM record (ligands, ions, waters)
    double occupancy = 1.0;  // PDB only
    double bFactor = 0.0;    // PDB only
    double charge = 0.0;     // e; PQR partial charge (0 for PDB)
    double radius = 0.0;     // Å; PQR radius (0 for PDB)

    bool isWater() const;
    bool isHydrogen() const { return element == "H" || element == "D"; }
};

struct Bond {
    std::uint32_t a = 0, b = 0;  // indices into Molecule::atoms, a < b
    bool operator==(const Bond&) const = default;
};

// Where a residue sits in the chain, as (number, insertion code): PDB orders residues this way.
struct ResidueId {
    char chain = ' ';
    int number = 0;
    char insertionCode = ' ';
    bool operator==(const ResidueId&) const = default;
};

// A HELIX or SHEET record: the residues from `first` to `last` (inclusive, same chain).
struct SecondaryStructure {
    enum class Kind { Helix, Sheet };
    Kind kind = Kind::Helix;
    ResidueId first, last;
    // Contains `r` when r lies between first and last in (number, insertion code) order.
    bool contains(const ResidueId& r) const;
};

// Atoms, bonds and secondary structure of a molecule, read from PDB or PQR.
struct Molecule {
    static constexpr std::string_view kDataTypeName = "Molecule";

    std::string name;  // the file it came from, for messages
    std::vector<Atom> atoms;
    std::vector<Bond> bonds;
    std::vector<SecondaryStructure> structures;
    bool hasCharges = false;  // PQR: every atom has a charge and a radius

    Bounds bounds() const;
    double netCharge() const;
    std::size_t count(SecondaryStructure::Kind kind) const;
};

// Element data for the elements of biomolecules and common ions (about 40 of them). Unknown
// symbols get kUnknownCovalentRadius and the CPK "other" colour (pink).
constexpr double kUnknownCovalentRadius = 1.5;
bool isKnownElement(std::string_view symbol);
// Single-bond covalent radius in Å (Cordero et al., Dalton Trans. 2008, 2832-2838).
double covalentRadius(std::string_view symbol);
// CPK colours as Jmol defines them (linear RGB in [0, 1], converted from Jmol's sRGB).
glm::vec3 cpkColor(std::string_view symbol);
// "ZN" -> "Zn", "c" -> "C".
std::string capitaliseElement(std::string_view symbol);

// The element an atom name implies, for files without an element column (PQR, old PDB).
// `nameField` is the 4-character PDB name field (columns 13-16) when the file has fixed
// columns, else the bare name. PDB alignment rule: a name starting in column 13 has a
// two-letter element ("ZN  ", "FE  "), one starting in column 14 a one-letter element (" CA " is
// carbon); leading digits and 4-letter hydrogen names ("HD21", "1HB ") are hydrogens. Without
// columns, a name that equals its residue name and is a known two-letter element is that ion
// ("ZN" in residue "ZN"); otherwise the first letter decides. Returns "" when nothing fits.
std::string inferElement(std::string_view nameField, std::string_view residueName,
                         bool fixedColumns);

// Bonds by distance: atoms a and b are bonded when
//     0.4 Å < |a - b| <= covalentRadius(a) + covalentRadius(b) + tolerance.
// (The lower limit keeps overlapping atoms, e.g. alternate conformations, from bonding.) A
// uniform grid of cells as large as the longest possible bond makes this O(n): each atom is
// compared only with the atoms of its own and the 26 neighbouring cells. Bonds come out sorted
// by (a, b).
std::vector<Bond> computeBonds(const std::vector<Atom>& atoms, double tolerance);

}  // namespace strata
