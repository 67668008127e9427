#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "data/molecule.h"

namespace strata {

enum class MoleculeFormat { Pdb, Pqr };

struct MoleculeReadOptions {
    bool dropWaters = false;  // leave out HOH/WAT/... residues
};

struct MoleculeReadResult {
    std::shared_ptr<Molecule> molecule;  // atoms and secondary structure; no bonds yet
    int models = 1;                      // MODEL records in the file (the first one is read)
    std::size_t alternatesDropped = 0;   // alternate-location records not kept
    std::size_t watersDropped = 0;
};

// Reads a PDB (.pdb, .ent) or PQR (.pqr) file, chosen by extension.
//
// PDB: fixed columns (wwPDB format 3.3). ATOM and HETATM records need columns 1-54 (up to z);
// occupancy, B-factor and element are optional (shorter lines are fine), and a blank element is
// inferred from the atom name (inferElement). The serial number is kept when it parses and 0
// otherwise (files beyond 99,999 atoms use hybrid-36 or '*****'). HELIX and SHEET records give
// the secondary structure; each SHEET record is one strand. CRLF line ends are accepted.
// Alternate locations: one record per atom is kept: the one with a blank or 'A' location, or the
// first listed when an atom has neither; the others are counted into alternatesDropped. Files
// with several models (MODEL ... ENDMDL): the first model is read, and a warning says so.
//
// PQR: whitespace-separated 'ATOM serial name resName [chain] resSeq x y z charge radius'
// (APBS/PDB2PQR); elements are inferred from the names; the molecule hasCharges.
//
// Every problem throws Error "<who>: '<path>': <what>"; malformed lines say
// "line N: ..." with the offending text and columns. A file without atoms is an error.
MoleculeReadResult readMolecule(const std::string& path, const MoleculeReadOptions& options = {},
                                const std::string& who = "MoleculeSource");

// The same for text in memory; `name` stands for the path in messages and Molecule::name.
MoleculeReadResult parseMolecule(std::string_view text, MoleculeFormat format,
                                 const std::string& name, const MoleculeReadOptions& options = {},
                                 const std::string& who = "MoleculeSource");

// {".pdb", ".ent", ".pqr"}
std::vector<std::string> moleculeExtensions();

}  // namespace strata
