#pragma once

#include "core/port.h"
#include "data/molecule.h"

namespace strata {

using MoleculeInport = Inport<Molecule>;
using MoleculeOutport = Outport<Molecule>;

}  // namespace strata
