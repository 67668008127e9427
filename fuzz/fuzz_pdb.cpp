// PDB and PQR molecules through readMolecule. The two formats share one corpus: every input is
// read as both, since a PDB record is also a line the PQR parser must survive and the other way
// round.
// Input: the bytes of a .pdb or .pqr file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.h"
#include "io/pdb_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    for (const char* extension : {".pdb", ".pqr"}) {
        const std::string path = strata::fuzz::writeInput(data, size, extension);
        strata::fuzz::readExpectingErrors([&] { strata::readMolecule(path); });
    }
    return 0;
}
