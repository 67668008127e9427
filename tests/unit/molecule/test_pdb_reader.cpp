// PDB and PQR parsing: fixed columns, short lines, element inference, CRLF, alternate
// locations, models, secondary structure, and the message of every kind of bad input.

#include "io/pdb_reader.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/logging.h"
#include "molecule_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::PdbAtomLine;
using test::pdbLine;

MoleculeReadResult parsePdb(const std::string& text, const MoleculeReadOptions& options = {}) {
    return parseMolecule(text, MoleculeFormat::Pdb, "test.pdb", options);
}
MoleculeReadResult parsePqr(const std::string& text) {
    return parseMolecule(text, MoleculeFormat::Pqr, "test.pqr");
}
std::string pdbError(const std::string& text) {
    return errorMessage([&] { parsePdb(text); });
}
std::string pqrError(const std::string& text) {
    return errorMessage([&] { parsePqr(text); });
}

// Two real lines of 1CA2.pdb.
constexpr const char* kZincLine =
    "HETATM 2041 ZN    ZN A 262      -6.788  -1.621  15.381  1.00  5.54          ZN  ";
constexpr const char* kHisLine =
    "ATOM      2  CA  HIS A   4       9.940   0.115   8.847  1.00 22.64           C  ";

TEST(PdbReader, ReadsEveryFixedColumnField) {
    const auto read = parsePdb(std::string(kHisLine) + "\n" + kZincLine + "\n");
    const Molecule& m = *read.molecule;
    ASSERT_EQ(m.atoms.size(), 2u);
    const Atom& ca = m.atoms[0];
    EXPECT_EQ(ca.serial, 2);
    EXPECT_EQ(ca.name, "CA");
    EXPECT_EQ(ca.element, "C");
    EXPECT_EQ(ca.residueName, "HIS");
    EXPECT_EQ(ca.chain, 'A');
    EXPECT_EQ(ca.residueNumber, 4);
    EXPECT_EQ(ca.insertionCode, ' ');
    EXPECT_EQ(ca.alternateLocation, ' ');
    EXPECT_FALSE(ca.hetero);
    EXPECT_EQ(ca.position, glm::dvec3(9.940, 0.115, 8.847));
    EXPECT_DOUBLE_EQ(ca.occupancy, 1.0);
    EXPECT_DOUBLE_EQ(ca.bFactor, 22.64);
    const Atom& zn = m.atoms[1];
    EXPECT_TRUE(zn.hetero);
    EXPECT_EQ(zn.name, "ZN");
    EXPECT_EQ(zn.element, "Zn");
    EXPECT_EQ(zn.residueNumber, 262);
    EXPECT_EQ(zn.position, glm::dvec3(-6.788, -1.621, 15.381));
    EXPECT_FALSE(m.hasCharges);
    EXPECT_EQ(read.models, 1);
    EXPECT_EQ(m.name, "test.pdb");
}

TEST(PdbReader, LinesMayEndAfterTheCoordinates) {
    // Columns 55-80 (occupancy, B-factor, element) are optional.
    const std::string line = std::string(kHisLine).substr(0, 54);
    const auto read = parsePdb(line + "\n");
    const Atom& a = read.molecule->atoms.at(0);
    EXPECT_EQ(a.position, glm::dvec3(9.940, 0.115, 8.847));
    EXPECT_DOUBLE_EQ(a.occupancy, 1.0);
    EXPECT_DOUBLE_EQ(a.bFactor, 0.0);
    EXPECT_EQ(a.element, "C");  // inferred from " CA "
}

TEST(PdbReader, InfersTheElementFromTheNameColumns) {
    struct Case {
        const char* nameField;
        const char* residue;
        const char* element;
    };
    const Case cases[] = {
        {" CA ", "ALA", "C"}, {"CA  ", "CA", "Ca"}, {"ZN  ", "ZN", "Zn"},  {" N  ", "GLY", "N"},
        {" OXT", "PHE", "O"}, {" SD ", "MET", "S"}, {"FE  ", "HEM", "Fe"}, {"CL  ", "CL", "Cl"},
        {"1HB ", "ALA", "H"}, {"HD21", "ASN", "H"}, {" HA ", "GLY", "H"},  {"CG1 ", "VAL", "C"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.nameField);
        PdbAtomLine atom;
        atom.name = c.nameField;
        atom.residue = c.residue;
        atom.element = "";
        const auto read = parsePdb(pdbLine(atom) + "\n");
        EXPECT_EQ(read.molecule->atoms.at(0).element, c.element);
    }
}

TEST(PdbReader, InfersElementsOfFreeFormatNames) {
    EXPECT_EQ(inferElement("CA", "ALA", false), "C");
    EXPECT_EQ(inferElement("CA", "CA", false), "Ca");
    EXPECT_EQ(inferElement("ZN", "ZN", false), "Zn");
    EXPECT_EQ(inferElement("HT1", "HIS", false), "H");
    EXPECT_EQ(inferElement("HD21", "ASN", false), "H");
    EXPECT_EQ(inferElement("OD1", "ASP", false), "O");
    EXPECT_EQ(inferElement("NA", "NA", false), "Na");
    EXPECT_EQ(inferElement("2HG", "GLU", false), "H");
    EXPECT_EQ(inferElement("*X", "UNK", false), "");
}

TEST(PdbReader, KeepsTheElementColumnAndCapitalisesIt) {
    PdbAtomLine atom;
    atom.name = "SE  ";
    atom.residue = "MSE";
    atom.element = "SE";
    EXPECT_EQ(parsePdb(pdbLine(atom)).molecule->atoms.at(0).element, "Se");
    atom.element = " C";
    atom.name = " CA ";  // the element column wins over the name
    atom.residue = "CA";
    EXPECT_EQ(parsePdb(pdbLine(atom)).molecule->atoms.at(0).element, "C");
}

TEST(PdbReader, CrLfLineEndsReadLikeLf) {
    const std::string lf = std::string(kHisLine) + "\n" + kZincLine + "\nEND\n";
    std::string crlf;
    for (char c : lf)
        crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    const auto a = parsePdb(lf), b = parsePdb(crlf);
    ASSERT_EQ(a.molecule->atoms.size(), b.molecule->atoms.size());
    for (std::size_t i = 0; i < a.molecule->atoms.size(); ++i) {
        EXPECT_EQ(a.molecule->atoms[i].position, b.molecule->atoms[i].position);
        EXPECT_EQ(a.molecule->atoms[i].element, b.molecule->atoms[i].element);
        EXPECT_EQ(a.molecule->atoms[i].name, b.molecule->atoms[i].name);
    }
    // A CRLF line cut after z is still long enough.
    const auto shortCrlf = parsePdb(std::string(kHisLine).substr(0, 54) + "\r\n");
    EXPECT_EQ(shortCrlf.molecule->atoms.at(0).element, "C");
}

TEST(PdbReader, KeepsOneAlternateLocationPerAtom) {
    std::string text;
    const auto add = [&](const std::string& name, char alt, int residue, double x) {
        PdbAtomLine a;
        a.name = name;
        a.altLoc = alt;
        a.residueNumber = residue;
        a.position = {x, 0, 0};
        text += pdbLine(a) + "\n";
    };
    add(" N  ", ' ', 1, 0.0);
    add(" CA ", 'A', 1, 1.0);  // A then B: A stays
    add(" CA ", 'B', 1, 1.5);
    add(" CB ", 'B', 1, 2.5);  // B then A: A replaces B in place
    add(" CB ", 'A', 1, 2.0);
    add(" CA ", 'B', 2, 3.5);  // neither blank nor A: the first listed stays
    add(" CA ", 'C', 2, 3.7);
    ScopedLogCapture log;
    const auto read = parsePdb(text);
    const auto& atoms = read.molecule->atoms;
    ASSERT_EQ(atoms.size(), 4u);
    EXPECT_EQ(atoms[0].name, "N");
    EXPECT_EQ(atoms[1].position.x, 1.0);
    EXPECT_EQ(atoms[1].alternateLocation, 'A');
    EXPECT_EQ(atoms[2].name, "CB");
    EXPECT_EQ(atoms[2].position.x, 2.0);
    EXPECT_EQ(atoms[2].alternateLocation, 'A');
    EXPECT_EQ(atoms[3].position.x, 3.5);
    EXPECT_EQ(atoms[3].alternateLocation, 'B');
    EXPECT_EQ(read.alternatesDropped, 3u);
    ASSERT_EQ(log.count(LogLevel::Info), 1);
    EXPECT_EQ(log.messages().at(0).text,
              "'test.pdb': 3 atoms have alternate locations; kept one each (blank or 'A', else the "
              "first), dropped 3 records");
}

TEST(PdbReader, ReadsTheFirstModelAndWarns) {
    PdbAtomLine a;
    std::string text = "MODEL        1\n";
    a.position = {1, 2, 3};
    text += pdbLine(a) + "\nENDMDL\nMODEL        2\n";
    a.position = {4, 5, 6};
    text += pdbLine(a) + "\n" + pdbLine(a) + "\nENDMDL\nMODEL        3\n" + pdbLine(a) +
            "\nENDMDL\nEND\n";
    ScopedLogCapture log;
    const auto read = parseMolecule(text, MoleculeFormat::Pdb, "nmr.pdb", {}, "MoleculeSource");
    ASSERT_EQ(read.molecule->atoms.size(), 1u);
    EXPECT_EQ(read.molecule->atoms[0].position, glm::dvec3(1, 2, 3));
    EXPECT_EQ(read.models, 3);
    ASSERT_EQ(log.count(LogLevel::Warn), 1);
    EXPECT_EQ(log.messages().at(0).source, "MoleculeSource");
    EXPECT_EQ(log.messages().at(0).text, "'nmr.pdb': 3 models; reading only the first");
}

TEST(PdbReader, HetatmWatersCanBeDropped) {
    PdbAtomLine protein, water, ion;
    water.record = ion.record = "HETATM";
    water.name = " O  ";
    water.residue = "HOH";
    water.element = " O";
    ion.name = "ZN  ";
    ion.residue = "ZN";
    ion.element = "ZN";
    const std::string text = pdbLine(protein) + "\n" + pdbLine(water) + "\n" + pdbLine(ion) + "\n" +
                             pdbLine(water) + "\n";
    const auto all = parsePdb(text);
    EXPECT_EQ(all.molecule->atoms.size(), 4u);
    EXPECT_TRUE(all.molecule->atoms[1].isWater());
    EXPECT_TRUE(all.molecule->atoms[1].hetero);
    MoleculeReadOptions dry;
    dry.dropWaters = true;
    const auto some = parsePdb(text, dry);
    ASSERT_EQ(some.molecule->atoms.size(), 2u);
    EXPECT_EQ(some.molecule->atoms[1].element, "Zn");
    EXPECT_EQ(some.watersDropped, 2u);
}

TEST(PdbReader, ReadsHelixAndSheetRecords) {
    const std::string text =
        "HELIX    5   E PRO A  155  ILE A  167  5158-163 RIGHT HANDED ALPHA        13    \n"
        "SHEET    2   S10 SER A  56  ASN A  61 -1  O  ILE A  59   N  ALA A 174           \n"
        "HELIX    1   1 GLY B   10A GLY B   12  1\n" +  // short line, insertion code
        std::string(kHisLine) +
        "\n";
    const auto read = parsePdb(text);
    const Molecule& m = *read.molecule;
    ASSERT_EQ(m.structures.size(), 3u);
    const SecondaryStructure& h = m.structures[0];
    EXPECT_EQ(h.kind, SecondaryStructure::Kind::Helix);
    EXPECT_EQ(h.first, (ResidueId{'A', 155, ' '}));
    EXPECT_EQ(h.last, (ResidueId{'A', 167, ' '}));
    const SecondaryStructure& s = m.structures[1];
    EXPECT_EQ(s.kind, SecondaryStructure::Kind::Sheet);
    EXPECT_EQ(s.first, (ResidueId{'A', 56, ' '}));
    EXPECT_EQ(s.last, (ResidueId{'A', 61, ' '}));
    EXPECT_EQ(m.structures[2].first, (ResidueId{'B', 10, 'A'}));
    EXPECT_EQ(m.count(SecondaryStructure::Kind::Helix), 2u);
    EXPECT_TRUE(h.contains({'A', 160, ' '}));
    EXPECT_TRUE(h.contains({'A', 167, ' '}));
    EXPECT_FALSE(h.contains({'A', 168, ' '}));
    EXPECT_FALSE(h.contains({'B', 160, ' '}));
    EXPECT_TRUE(m.structures[2].contains({'B', 10, 'B'}));
    EXPECT_FALSE(m.structures[2].contains({'B', 10, ' '}));
}

TEST(PqrReader, ReadsChargesRadiiWithAndWithoutChain) {
    const std::string text =
        "REMARK   1 PQR file\n"
        "ATOM      1  N   HIS     1      10.610  -0.430   7.576 -0.300 1.800\n"
        "ATOM      2  HT1 HIS     1      11.196   0.268   7.074 0.350 0.800\r\n"
        "ATOM   2482  ZN  ZN   257      -6.191  -1.416  15.768 2.000 1.400\n"
        "HETATM    4  CA  CA  B  52A      1.0 2.0 3.0   +1.5  1.2\n"
        "TER\nEND\n";
    const auto read = parsePqr(text);
    const Molecule& m = *read.molecule;
    EXPECT_TRUE(m.hasCharges);
    ASSERT_EQ(m.atoms.size(), 4u);
    EXPECT_EQ(m.atoms[0].element, "N");
    EXPECT_EQ(m.atoms[0].residueName, "HIS");
    EXPECT_EQ(m.atoms[0].residueNumber, 1);
    EXPECT_EQ(m.atoms[0].chain, ' ');
    EXPECT_EQ(m.atoms[0].position, glm::dvec3(10.610, -0.430, 7.576));
    EXPECT_DOUBLE_EQ(m.atoms[0].charge, -0.3);
    EXPECT_DOUBLE_EQ(m.atoms[0].radius, 1.8);
    EXPECT_EQ(m.atoms[1].element, "H");
    EXPECT_EQ(m.atoms[2].element, "Zn");
    EXPECT_DOUBLE_EQ(m.atoms[2].charge, 2.0);
    EXPECT_EQ(m.atoms[2].serial, 2482);
    EXPECT_EQ(m.atoms[3].element, "Ca");
    EXPECT_EQ(m.atoms[3].chain, 'B');
    EXPECT_EQ(m.atoms[3].residueNumber, 52);
    EXPECT_EQ(m.atoms[3].insertionCode, 'A');
    EXPECT_TRUE(m.atoms[3].hetero);
    EXPECT_NEAR(m.netCharge(), 3.55, 1e-12);
}

TEST(MoleculeReader, BadPdbLinesNameTheFileLineAndColumns) {
    PdbAtomLine a;
    std::string bad = pdbLine(a);
    bad.replace(30, 8, "  1.2ab ");
    EXPECT_EQ(pdbError("REMARK\n" + bad + "\n"),
              "MoleculeSource: 'test.pdb': line 2: x (columns 31-38) is not a number: '  1.2ab '");

    std::string badZ = pdbLine(a);
    badZ.replace(46, 8, "     nan");
    EXPECT_EQ(pdbError(badZ),
              "MoleculeSource: 'test.pdb': line 1: z (columns 47-54) is not a number: '     nan'");

    const std::string shortLine = std::string(kHisLine).substr(0, 40);
    EXPECT_EQ(pdbError(shortLine + "\n"),
              "MoleculeSource: 'test.pdb': line 1: ATOM record is 40 characters long; x, y, z need "
              "columns 31-54: '" +
                  shortLine + "'");

    std::string badResidue = pdbLine(a);
    badResidue.replace(22, 4, "  x1");
    EXPECT_EQ(pdbError(badResidue),
              "MoleculeSource: 'test.pdb': line 1: residue number (columns 23-26) is not an "
              "integer: '  x1'");

    std::string badOccupancy = pdbLine(a);
    badOccupancy.replace(54, 6, "  1.0.");
    EXPECT_EQ(
        pdbError(badOccupancy),
        "MoleculeSource: 'test.pdb': line 1: occupancy (columns 55-60) is not a number: '  1.0.'");

    a.element = "1X";
    EXPECT_EQ(pdbError(pdbLine(a)),
              "MoleculeSource: 'test.pdb': line 1: element (columns 77-78) is not an element "
              "symbol: '1X'");

    a.element = "";
    a.name = "*AB ";
    EXPECT_EQ(
        pdbError(pdbLine(a)),
        "MoleculeSource: 'test.pdb': line 1: cannot infer the element from atom name '*AB'; give "
        "it in columns 77-78");
    a.name = "    ";
    EXPECT_EQ(pdbError(pdbLine(a)),
              "MoleculeSource: 'test.pdb': line 1: atom name (columns 13-16) is blank");
}

TEST(MoleculeReader, BadSecondaryStructureRecords) {
    EXPECT_EQ(pdbError("HELIX    1   1 GLY A   10\n"),
              "MoleculeSource: 'test.pdb': line 1: HELIX record is 25 characters long; the residue "
              "range needs columns up to 37: 'HELIX    1   1 GLY A   10'");
    EXPECT_EQ(pdbError("SHEET    1   S10 SER A 173  ASP B 175  0\n"),
              "MoleculeSource: 'test.pdb': line 1: SHEET record spans chains 'A' and 'B'");
    EXPECT_EQ(pdbError("HELIX    1   1 GLY A   1x  GLY A   12  1\n"),
              "MoleculeSource: 'test.pdb': line 1: first residue number (columns 22-25) is not an "
              "integer: '  1x'");
}

TEST(MoleculeReader, BadPqrLines) {
    EXPECT_EQ(
        pqrError("ATOM 1 N HIS 1 10.6 -0.4 7.5 -0.3\n"),
        "MoleculeSource: 'test.pqr': line 1: expected 'ATOM serial name resName [chain] resSeq x "
        "y z charge radius' (10 or 11 fields), got 9: 'ATOM 1 N HIS 1 10.6 -0.4 7.5 -0.3'");
    EXPECT_EQ(pqrError("\nATOM 1 N HIS 1 10.6 -0.4 7.5 -0.3q 1.8\n"),
              "MoleculeSource: 'test.pqr': line 2: charge (field 9) is not a number: '-0.3q'");
    EXPECT_EQ(
        pqrError("ATOM 1 N HIS AB 1 10.6 -0.4 7.5 -0.3 1.8\n"),
        "MoleculeSource: 'test.pqr': line 1: chain identifier must be one character, got 'AB'");
    EXPECT_EQ(pqrError("ATOM 1 N HIS 1 10.6 -0.4 7.5 -0.3 -1.8\n"),
              "MoleculeSource: 'test.pqr': line 1: radius (field 10) is negative: '-1.8'");
    EXPECT_EQ(
        pqrError("ATOM 1 N HIS one 10.6 -0.4 7.5 -0.3 1.8\n"),
        "MoleculeSource: 'test.pqr': line 1: residue number (field 5) is not an integer: 'one'");
    EXPECT_EQ(pqrError("ATOM 1 N HIS 1 10.6 y 7.5 -0.3 1.8\n"),
              "MoleculeSource: 'test.pqr': line 1: y (field 7) is not a number: 'y'");
}

TEST(MoleculeReader, AFileWithoutAtomsIsAnError) {
    EXPECT_EQ(pdbError(""), "MoleculeSource: 'test.pdb': no atoms (no ATOM or HETATM records)");
    EXPECT_EQ(pdbError("HEADER    EMPTY\nREMARK nothing\nEND\n"),
              "MoleculeSource: 'test.pdb': no atoms (no ATOM or HETATM records)");
    EXPECT_EQ(pqrError("REMARK only\n"),
              "MoleculeSource: 'test.pqr': no atoms (no ATOM or HETATM records)");
    PdbAtomLine water;
    water.record = "HETATM";
    water.name = " O  ";
    water.residue = "HOH";
    water.element = " O";
    MoleculeReadOptions dry;
    dry.dropWaters = true;
    EXPECT_EQ(errorMessage([&] { parsePdb(pdbLine(water) + "\n" + pdbLine(water) + "\n", dry); }),
              "MoleculeSource: 'test.pdb': no atoms left after dropping 2 water atoms");
}

TEST(MoleculeReader, FilesByExtension) {
    test::TempDir dir;
    const std::string pdb = dir.file("one.PDB"), pqr = dir.file("one.pqr"),
                      txt = dir.file("one.txt");
    test::writeText(pdb, std::string(kHisLine) + "\n");
    test::writeText(pqr, "ATOM 1 N HIS 1 10.6 -0.4 7.5 -0.3 1.8\n");
    test::writeText(txt, "x");
    EXPECT_FALSE(readMolecule(pdb).molecule->hasCharges);
    EXPECT_EQ(readMolecule(pdb).molecule->name, pdb);
    EXPECT_TRUE(readMolecule(pqr).molecule->hasCharges);
    EXPECT_EQ(errorMessage([&] { readMolecule(txt); }),
              "MoleculeSource: '" + txt +
                  "': unsupported file type '.txt' (supported: .pdb, .ent, .pqr)");
    EXPECT_EQ(errorMessage([&] { readMolecule(dir.file("none.pdb")); }),
              "MoleculeSource: '" + dir.file("none.pdb") + "': file not found");
    const std::string broken = dir.file("broken.pdb");
    test::writeText(broken, "ATOM      1  CA  ALA A   1    \n");
    EXPECT_EQ(errorMessage([&] { readMolecule(broken); }),
              "MoleculeSource: '" + broken +
                  "': line 1: ATOM record is 30 characters long; x, y, z "
                  "need columns 31-54: 'ATOM      1  CA  ALA A   1    '");
}

TEST(Elements, RadiiAndColours) {
    EXPECT_DOUBLE_EQ(covalentRadius("C"), 0.76);
    EXPECT_DOUBLE_EQ(covalentRadius("Zn"), 1.22);
    EXPECT_DOUBLE_EQ(covalentRadius("Xx"), kUnknownCovalentRadius);
    EXPECT_TRUE(isKnownElement("Fe"));
    EXPECT_FALSE(isKnownElement("FE"));  // symbols are capitalised first
    EXPECT_EQ(capitaliseElement(" ZN"), "Zn");
    // Jmol's oxygen FF0D0D in linear RGB (the sRGB curve: 13/255 is above its linear toe).
    const glm::vec3 o = cpkColor("O");
    EXPECT_FLOAT_EQ(o.r, 1.0f);
    EXPECT_NEAR(o.g, std::pow((13.0 / 255.0 + 0.055) / 1.055, 2.4), 1e-7);
    // Carbon 909090 is 0.2789 linear, which PNG's sRGB encoding turns back into 0x90.
    EXPECT_NEAR(cpkColor("C").r, 0.2789, 1e-4);
    EXPECT_EQ(cpkColor("H"), glm::vec3(1.0f));
    EXPECT_NE(cpkColor("Unknown"), cpkColor("C"));
}

}  // namespace
}  // namespace strata
