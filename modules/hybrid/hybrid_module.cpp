#include "hybrid_module.h"

#include "core/processor_factory.h"
#include "gl/shader_source.h"
#include "processors/geometry/bounding_box_mesh.h"
#include "processors/geometry/iso_surface.h"
#include "processors/mesh/mesh_appearance.h"
#include "processors/output/image_writer.h"
#include "processors/output/mesh_writer.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "processors/sources/mesh_source.h"
#include "processors/sources/volume_source.h"

namespace strata {

void registerHybridModule(ProcessorFactory& factory) {
    gl::ShaderSearchPath::addDirectory(STRATA_GLSL_DIR);

    factory.registerProcessor<VolumeSource>();
    factory.registerProcessor<MeshSource>();
    factory.registerProcessor<MeshAppearance>();
    factory.registerProcessor<BoundingBoxMesh>();
    factory.registerProcessor<IsoSurface>();
    factory.registerProcessor<FragmentCollector>();
    factory.registerProcessor<HybridCompositor>();
    factory.registerProcessor<ImageWriter>();
    factory.registerProcessor<MeshWriter>();
}

}  // namespace strata
