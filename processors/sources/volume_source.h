#pragma once

#include "core/processor.h"
#include "data/roles.h"
#include "io/vtk_series.h"
#include "io/vtk_volume_reader.h"
#include "ports/volume_port.h"

namespace strata {

// Reads a volume from a file: VTK legacy structured points (.vtk), VTK XML image data (.vti,
// .pvti), MetaImage (.mha/.mhd), OpenDX (.dx), Gaussian cube (.cube) or NRRD (.nrrd/.nhdr),
// keeping spacing, origin and orientation; VTK XML grids (.vtu, .pvtu, .vtr, .vts, .vtm) are
// resampled onto a regular grid of `resolution` samples, NaN outside the data; a .pvd series
// reads the step `time` picks (io/volume_reader.h). A time change re-reads the file when it
// selects another step (or the file changed on disk), else keeps the volume.
//
// A data-parallel rank (PieceRole) gives it the world box it must cover: it reads the grid from
// the file's header, then only the voxels the box needs with one to spare (NRRD raw data, row
// by row); formats that cannot be read in part are read whole and cropped, and the statistics
// say which ("piece": readInPart).
class VolumeSource : public Processor, public PieceRole {
public:
    explicit VolumeSource(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

    Processor& processor() override { return *this; }
    void setRegion(const std::optional<Bounds>& region) override;
    std::shared_ptr<const Volume> wholeGrid() override;

private:
    VolumeReadOptions readOptions() const;
    // The stamp of the file and the options (a change re-reads).
    std::string sourceStamp(const std::string& path, const VolumeReadOptions& options) const;

    FilePathProperty file_;
    StringProperty field_;
    IntVec3Property resolution_;
    EnumProperty<SeriesTime::Mode> timeMode_;
    FloatProperty time_;
    VolumeOutport volume_;
    SeriesInfo series_;
    std::string readStamp_;  // sourceReadStamp of the data on the outport, and the options
    // Pieces: the box to cover, the whole grid (no voxels once a piece is cut), its stamp, and
    // whether the grid and the piece were read in part.
    std::optional<Bounds> region_;
    std::shared_ptr<const Volume> grid_;
    std::string gridStamp_;
    bool gridInPart_ = false, pieceInPart_ = false;
};

}  // namespace strata
