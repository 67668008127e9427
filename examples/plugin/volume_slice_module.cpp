// The volume_slice module: what Strata's loader calls (hybrid/module.h). It registers the one
// processor and puts the module's shaders (glsl/ next to volume_slice.so) on the search path.

#include "hybrid/module.h"
#include "volume_slice.h"

namespace volume_slice {

void registerModule(strata::ModuleContext& context) {
    context.registerProcessor<VolumeSlice>();
    context.addShaderDirectory("glsl");
}

}  // namespace volume_slice

STRATA_MODULE("volume_slice", volume_slice::registerModule)
