#pragma once

namespace strata {

class ProcessorFactory;

// The hybrid-rendering plugin module: registers every processor it provides and adds the
// project's glsl/ folder to the shader search path.
void registerHybridModule(ProcessorFactory& factory);

}  // namespace strata
