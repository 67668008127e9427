#include "hybrid_module.h"

#include "core/processor_factory.h"
#include "gl/shader_source.h"
#include "processors/annotation/color_legend.h"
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
#include "processors/output/deep_image_writer.h"
#include "processors/output/image_writer.h"
#include "processors/output/mesh_writer.h"
#include "processors/output/volume_writer.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "processors/sources/mesh_source.h"
#include "processors/sources/volume_source.h"
#include "processors/volume/volume_appearance.h"

namespace strata {

void registerHybridModule(ProcessorFactory& factory) {
    factory.registerProcessor<VolumeSource>(kHybridModule);
    factory.registerProcessor<MeshSource>(kHybridModule);
    factory.registerProcessor<MeshAppearance>(kHybridModule);
    factory.registerProcessor<BoundingBoxMesh>(kHybridModule);
    factory.registerProcessor<IsoSurface>(kHybridModule);
    factory.registerProcessor<NoiseVolume>(kHybridModule);
    factory.registerProcessor<LicVolume>(kHybridModule);
    factory.registerProcessor<StreamTubes>(kHybridModule);
    factory.registerProcessor<FragmentCollector>(kHybridModule);
    factory.registerProcessor<HybridCompositor>(kHybridModule);
    factory.registerProcessor<VolumeAppearance>(kHybridModule);
    factory.registerProcessor<ImageWriter>(kHybridModule);
    factory.registerProcessor<DeepImageWriter>(kHybridModule);
    factory.registerProcessor<MeshWriter>(kHybridModule);
    factory.registerProcessor<MoleculeSource>(kHybridModule);
    factory.registerProcessor<LicoriceMesh>(kHybridModule);
    factory.registerProcessor<RibbonMesh>(kHybridModule);
    factory.registerProcessor<ChargeVolume>(kHybridModule);
    factory.registerProcessor<VolumeWriter>(kHybridModule);
    factory.registerProcessor<ColorLegend>(kHybridModule);
}

}  // namespace strata
