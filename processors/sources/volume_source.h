#pragma once

#include "core/processor.h"
#include "ports/volume_port.h"

namespace strata {

// Reads a volume from a file: VTK legacy structured points (.vtk), VTK XML image data (.vti),
// MetaImage (.mha/.mhd), OpenDX (.dx), Gaussian cube (.cube) or NRRD (.nrrd/.nhdr), keeping
// spacing, origin and orientation (io/volume_reader.h).
class VolumeSource : public Processor {
public:
    explicit VolumeSource(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    FilePathProperty file_;
    StringProperty field_;
    VolumeOutport volume_;
};

}  // namespace strata
