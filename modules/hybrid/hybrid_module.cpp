#include "hybrid_module.h"

#include "core/processor_factory.h"
#include "gl/shader_source.h"
#include "processors/flow/lic_volume.h"
#include "processors/flow/noise_volume.h"
#include "processors/flow/stream_tubes.h"
#include "processors/geometry/bounding_box_mesh.h"
#include "processors/geometry/iso_surface.h"
#include "processors/mesh/mesh_appearance.h"
#include "processors/molecule/charge_volume.h"
#include "processors/molecule/licorice_mesh.h"
#include "processors/molecule/molecule_source.h"
#include "processors/molecule/ribbon_mesh.h"
#include "processors/output/image_writer.h"
#include "processors/output/mesh_writer.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "processors/sources/mesh_source.h"
#include "processors/sources/volume_source.h"
#include "processors/volume/volume_appearance.h"

namespace strata {

void registerHybridModule(ProcessorFactory& factory) {
    factory.registerProcessor<VolumeSource>();
    factory.registerProcessor<MeshSource>();
    factory.registerProcessor<MeshAppearance>();
    factory.registerProcessor<BoundingBoxMesh>();
    factory.registerProcessor<IsoSurface>();
    factory.registerProcessor<NoiseVolume>();
    factory.registerProcessor<LicVolume>();
    factory.registerProcessor<StreamTubes>();
    factory.registerProcessor<FragmentCollector>();
    factory.registerProcessor<HybridCompositor>();
    factory.registerProcessor<VolumeAppearance>();
    factory.registerProcessor<ImageWriter>();
    factory.registerProcessor<MeshWriter>();
    factory.registerProcessor<MoleculeSource>();
    factory.registerProcessor<LicoriceMesh>();
    factory.registerProcessor<RibbonMesh>();
    factory.registerProcessor<ChargeVolume>();
}

}  // namespace strata
