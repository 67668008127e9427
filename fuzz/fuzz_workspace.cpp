// Workspace JSON through Workspace::loadFromString (what Workspace::load runs on a file's text),
// with the hybrid module's processors registered, so that real processor types and their
// properties (cameras, transfer functions, options, ranges) parse the values. A workspace that
// loads must also compile or fail with an Error, and must survive save -> load -> save
// byte-identical (docs/workspaces.md); a saved workspace that does not load again is a finding.
// Input: the bytes of a workspace .json file.

#include <cstddef>
#include <cstdint>
#include <string>

#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "fuzz_support.h"
#include "hybrid/hybrid_module.h"

namespace {

const strata::ProcessorFactory& hybridFactory() {
    static const strata::ProcessorFactory factory = [] {
        strata::ProcessorFactory f;
        strata::registerHybridModule(f);
        return f;
    }();
    return factory;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using strata::fuzz::fail;
    const strata::ProcessorFactory& factory = hybridFactory();
    const std::string text(reinterpret_cast<const char*>(data), size);
    const auto& directory = strata::fuzz::scratchDir();
    strata::Network network;
    try {
        strata::Workspace::loadFromString(network, factory, text, "fuzz.json", directory);
    } catch (const strata::Error& e) {
        strata::fuzz::expectedError(e);
        return 0;
    }
    strata::fuzz::readExpectingErrors([&] { network.compile(); });
    const std::string saved = strata::Workspace::toString(network);
    strata::Network reloaded;
    try {
        strata::Workspace::loadFromString(reloaded, factory, saved, "saved.json", directory);
    } catch (const strata::Error& e) {
        fail(std::string("a loaded workspace, saved, does not load again: ") + e.what() +
             "\nsaved:\n" + saved);
    }
    if (strata::Workspace::toString(reloaded) != saved) {
        fail("save -> load -> save is not byte-identical:\n" + saved + "\nthen:\n" +
             strata::Workspace::toString(reloaded));
    }
    return 0;
}
