#pragma once

// Writing a plugin module: a shared library with processors (their shaders, their port types)
// that Strata loads at run time (hybrid/module_loader.h: `strata --module FILE`,
// STRATA_MODULE_PATH). A module's source says, once:
//
//   void registerMyModule(strata::ModuleContext& context) {
//       context.registerProcessor<MyProcessor>();
//       context.addShaderDirectory("glsl");  // next to the module's file
//   }
//   STRATA_MODULE("my_module", registerMyModule)
//
// STRATA_MODULE defines the module's one exported symbol, `strata_module_info`, a C function
// returning what the loader checks before it runs any of the module's C++: the Strata version
// and C++ library the module was compiled against (core/version.h). See docs/plugins.md.

#include <cstdint>
#include <filesystem>
#include <string>

#include "core/processor_factory.h"
#include "core/version.h"

namespace strata {

// What a module's registration function is handed: where to register its processors (under
// the module's name) and where the module lies, for its shaders and data.
class ModuleContext {
public:
    ModuleContext(std::string name, std::filesystem::path file, ProcessorFactory& processors);

    // The module's name, as STRATA_MODULE gave it.
    const std::string& name() const { return name_; }
    // The module's file (canonical) and the folder it lies in.
    const std::filesystem::path& file() const { return file_; }
    std::filesystem::path directory() const { return file_.parent_path(); }

    // P has a constructor P(std::string identifier) and a static processorInfo() (as the
    // built-in processors). Throws Error when the type is taken.
    template <typename P>
    void registerProcessor() {
        processors_.registerProcessor<P>(name_);
    }
    void registerProcessor(const ProcessorInfo& info, ProcessorFactory::Creator creator);

    // Puts `folder` (relative to directory() unless absolute) on the shader search path, after
    // Strata's own shaders (gl/shader_source.h). Shaders are found by root-relative paths, so a
    // module keeps its own under a folder of its name ("volume_slice/slice.comp") and may
    // #include Strata's ("util/bindings.h"). Throws Error "module 'x': shader folder '...' is not
    // a folder".
    void addShaderDirectory(const std::filesystem::path& folder);

private:
    std::string name_;
    std::filesystem::path file_;
    ProcessorFactory& processors_;
};

}  // namespace strata

// The version of StrataModuleInfo's layout this Strata reads.
#define STRATA_MODULE_LAYOUT 1u
// The symbol every module exports (STRATA_MODULE defines it).
#define STRATA_MODULE_ENTRY_POINT "strata_module_info"

// What `strata_module_info()` returns. Plain C data, so that the loader can read it whatever
// compiler built the module. `layout` and `strataVersion` stay the first two fields in every
// layout, so any Strata can say which version a module was built against before it looks at
// anything else; the loader calls `registerModule` (C++) only after the version and `abiTag`
// matched its own.
struct StrataModuleInfo {
    std::uint32_t layout;       // STRATA_MODULE_LAYOUT
    const char* strataVersion;  // STRATA_VERSION_STRING at the module's build: "0.1.0"
    const char* abiTag;         // STRATA_ABI_TAG at the module's build: "libstdc++"
    const char* name;           // "volume_slice": letters, digits, '_', '-'
    void (*registerModule)(strata::ModuleContext* context);
};

#define STRATA_MODULE_EXPORT __attribute__((visibility("default")))

// Defines the module's entry point. NAME: a string literal; REGISTER: a function
// void(strata::ModuleContext&), which may throw strata::Error (the loader reports it with the
// module's file). Use it once per module, at namespace scope, outside any namespace.
#define STRATA_MODULE(NAME, REGISTER)                                              \
    extern "C" STRATA_MODULE_EXPORT const StrataModuleInfo* strata_module_info() { \
        static const StrataModuleInfo info{                                        \
            STRATA_MODULE_LAYOUT, STRATA_VERSION_STRING, STRATA_ABI_TAG, NAME,     \
            [](strata::ModuleContext* context) { REGISTER(*context); }};           \
        return &info;                                                              \
    }
