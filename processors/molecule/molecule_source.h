#pragma once

#include "core/processor.h"
#include "ports/molecule_port.h"

namespace strata {

// Reads a molecule from PDB or PQR: atoms (element, residue, chain, HETATM), the HELIX/SHEET
// secondary structure, PQR charges and radii; bonds come from covalent radii and distances.
class MoleculeSource : public Processor {
public:
    explicit MoleculeSource(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override { return statistics_; }

private:
    FilePathProperty file_;
    BoolProperty dropWaters_;
    FloatProperty bondTolerance_;
    MoleculeOutport molecule_;
    Json statistics_ = Json::object();
};

}  // namespace strata
