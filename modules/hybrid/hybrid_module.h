#pragma once

namespace strata {

class ProcessorFactory;

// The name the built-in processors carry in the factory (ProcessorFactory::module).
inline constexpr const char* kHybridModule = "hybrid";

// The built-in module: registers every processor Strata provides, under the module name
// "hybrid". Its shaders are Strata's own (core/install_paths.h), always on the shader search
// path. Plugin modules are loaded with hybrid/module_loader.h.
void registerHybridModule(ProcessorFactory& factory);

}  // namespace strata
