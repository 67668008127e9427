// The modules the loader must refuse, one per build of this file (PLUGIN_TEST_BAD_<CASE>, see
// CMakeLists.txt). Those that write strata_module_info by hand do what STRATA_MODULE does, with
// one field wrong.

#include "core/error.h"
#include "core/processor.h"
#include "hybrid/module.h"

#ifndef PLUGIN_TEST_CLASH_TYPE
#define PLUGIN_TEST_CLASH_TYPE "Clashing"
#endif

namespace {

// Registers a processor of the given type name (to clash with another module's).
class Clashing : public strata::Processor {
public:
    explicit Clashing(std::string identifier) : Processor(std::move(identifier)) {}
    static const strata::ProcessorInfo& processorInfo() {
        static const strata::ProcessorInfo info{PLUGIN_TEST_CLASH_TYPE, "Clashing", "Test",
                                                "Has the name of another module's processor."};
        return info;
    }
    const strata::ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {}
};

[[maybe_unused]] void registerRefused(strata::ModuleContext&) {
    throw strata::Error("the registration of a refused module ran");
}

[[maybe_unused]] void registerThrowing(strata::ModuleContext&) {
    throw strata::Error("plugin_test_throws: its licence file is missing");
}

[[maybe_unused]] void registerClashing(strata::ModuleContext& context) {
    context.registerProcessor<Clashing>();
}

}  // namespace

#define PLUGIN_TEST_HAND_WRITTEN(LAYOUT, VERSION, ABI, NAME)                       \
    extern "C" STRATA_MODULE_EXPORT const StrataModuleInfo* strata_module_info() { \
        static const StrataModuleInfo info{                                        \
            LAYOUT, VERSION, ABI, NAME,                                            \
            [](strata::ModuleContext* context) { registerRefused(*context); }};    \
        return &info;                                                              \
    }

#if defined(PLUGIN_TEST_BAD_VERSION)
PLUGIN_TEST_HAND_WRITTEN(STRATA_MODULE_LAYOUT, "0.0.9", STRATA_ABI_TAG, "plugin_test_old")
#elif defined(PLUGIN_TEST_BAD_ABI)
PLUGIN_TEST_HAND_WRITTEN(STRATA_MODULE_LAYOUT, STRATA_VERSION_STRING, "libc++ (test)",
                         "plugin_test_abi")
#elif defined(PLUGIN_TEST_BAD_LAYOUT)
PLUGIN_TEST_HAND_WRITTEN(99u, STRATA_VERSION_STRING, STRATA_ABI_TAG, "plugin_test_layout")
#elif defined(PLUGIN_TEST_BAD_NAME)
PLUGIN_TEST_HAND_WRITTEN(STRATA_MODULE_LAYOUT, STRATA_VERSION_STRING, STRATA_ABI_TAG, "plugin test")
#elif defined(PLUGIN_TEST_BAD_RESERVED)
PLUGIN_TEST_HAND_WRITTEN(STRATA_MODULE_LAYOUT, STRATA_VERSION_STRING, STRATA_ABI_TAG, "hybrid")
#elif defined(PLUGIN_TEST_BAD_THROWS)
STRATA_MODULE("plugin_test_throws", registerThrowing)
#elif defined(PLUGIN_TEST_BAD_CLASH)
STRATA_MODULE(PLUGIN_TEST_CLASH_MODULE, registerClashing)
#elif defined(PLUGIN_TEST_BAD_NO_ENTRY)
// A shared library, but not a module: no strata_module_info.
extern "C" STRATA_MODULE_EXPORT int plugin_test_no_entry() {
    return 1;
}
#else
#error "define one PLUGIN_TEST_BAD_<CASE>"
#endif
