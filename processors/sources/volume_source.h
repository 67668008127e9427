#pragma once

#include "core/processor.h"
#include "io/vtk_series.h"
#include "ports/volume_port.h"

namespace strata {

// Reads a volume from a file: VTK legacy structured points (.vtk), VTK XML image data (.vti,
// .pvti), MetaImage (.mha/.mhd), OpenDX (.dx), Gaussian cube (.cube) or NRRD (.nrrd/.nhdr),
// keeping spacing, origin and orientation; VTK XML grids (.vtu, .pvtu, .vtr, .vts, .vtm) are
// resampled onto a regular grid of `resolution` samples, NaN outside the data; a .pvd series
// reads the step `time` picks (io/volume_reader.h). A time change re-reads the file when it
// selects another step (or the file changed on disk), else keeps the volume.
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
    IntVec3Property resolution_;
    EnumProperty<SeriesTime::Mode> timeMode_;
    FloatProperty time_;
    VolumeOutport volume_;
    SeriesInfo series_;
    std::string readStamp_;  // sourceReadStamp of the data on the outport, and the options
};

}  // namespace strata
