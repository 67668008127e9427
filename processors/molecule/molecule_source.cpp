#include "molecule_source.h"

#include "io/pdb_reader.h"

namespace strata {

const ProcessorInfo& MoleculeSource::processorInfo() {
    static const ProcessorInfo info{
        "MoleculeSource", "Molecule Source", "Data Input",
        "Reads a molecule from PDB (.pdb, .ent) or PQR (.pqr): atoms, HETATM groups, HELIX/SHEET "
        "secondary structure, PQR charges and radii (first model only; one alternate location "
        "per atom: blank or 'A'). Bonds join atoms closer than the sum of their covalent radii "
        "plus the tolerance."};
    return info;
}

MoleculeSource::MoleculeSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "PDB or PQR file, relative to the workspace or on the data search path",
            moleculeExtensions()),
      dropWaters_("dropWaters", "Drop waters", false,
                  "Leave out water molecules (residues HOH, WAT, H2O, DOD, SOL, TIP, TIP3, SPC)"),
      bondTolerance_("bondTolerance", "Bond tolerance", 0.45, 0.0, 2.0,
                     "Å added to the sum of two covalent radii for the longest bond between them"),
      molecule_("molecule", "Atoms, bonds and secondary structure (Å)") {
    addProperty(file_);
    addProperty(dropWaters_);
    addProperty(bondTolerance_);
    addPort(molecule_);
}

void MoleculeSource::process() {
    MoleculeReadOptions options;
    options.dropWaters = dropWaters_.get();
    MoleculeReadResult read = readMolecule(file_.resolve(), options, info().identifier);
    std::shared_ptr<Molecule> molecule = read.molecule;
    molecule->bonds = computeBonds(molecule->atoms, bondTolerance_.get());

    std::size_t hetero = 0;
    for (const Atom& a : molecule->atoms)
        hetero += a.hetero ? 1 : 0;
    statistics_ = Json::object();
    statistics_["atoms"] = molecule->atoms.size();
    statistics_["heteroAtoms"] = hetero;
    statistics_["bonds"] = molecule->bonds.size();
    statistics_["helices"] = molecule->count(SecondaryStructure::Kind::Helix);
    statistics_["strands"] = molecule->count(SecondaryStructure::Kind::Sheet);
    statistics_["models"] = read.models;
    statistics_["alternatesDropped"] = read.alternatesDropped;
    statistics_["watersDropped"] = read.watersDropped;
    if (molecule->hasCharges)
        statistics_["netCharge"] = molecule->netCharge();
    molecule_.setData(std::move(molecule));
}

}  // namespace strata
