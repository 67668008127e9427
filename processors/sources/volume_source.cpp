#include "volume_source.h"

#include "core/json_format.h"
#include "io/volume_reader.h"

namespace strata {

const ProcessorInfo& VolumeSource::processorInfo() {
    // The formats are the volume registry's (io/volume_reader.h) when the processor is
    // registered.
    static const ProcessorInfo info{
        "VolumeSource", "Volume Source", "Data Input",
        "Reads a scalar or vector volume and the named array: " + volumeFormatsHelp() +
            "; and any format a plugin module registers. VTK XML grids are resampled onto a "
            "regular grid, NaN (empty) outside the data; .pvd time series read the step the "
            "time picks. NaN/Inf voxels are counted and treated as empty."};
    return info;
}

VolumeSource::VolumeSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "Volume file, relative to the workspace or on the data search path",
            volumeExtensions()),
      field_("field", "Field", "",
             "Array to read (VTK point data, or cell data of a resampled grid; an OpenDX array; "
             "a cube orbital 'mo<n>'); empty takes the active scalars or the first array"),
      resolution_("resolution", "Resolution", glm::ivec3(64), glm::ivec3(2), glm::ivec3(2048),
                  "Samples along x, y, z of the grid that unstructured, rectilinear and "
                  "structured data are resampled onto (over the data's bounds: point data from "
                  "corner to corner, cell data at the centres of equal cells); image data "
                  "ignores it"),
      timeMode_("timeMode", "Time mode", seriesTimeModes(), SeriesTime::Mode::Index,
                "How `time` picks the step of a .pvd series: 'index' (0 is the first step) or "
                "'value' (the last step at or before that time)"),
      time_("time", "Time", 0.0, -1e300, 1e300,
            "The step of a .pvd series to read, as an index or a time value (timeMode); "
            "other files ignore it"),
      volume_("volume", "The volume in world coordinates") {
    addProperty(file_);
    addProperty(field_);
    addProperty(resolution_);
    addProperty(timeMode_);
    addProperty(time_);
    addPort(volume_);
}

VolumeReadOptions VolumeSource::readOptions() const {
    VolumeReadOptions options;
    options.field = field_.get();
    options.resolution = resolution_.get();
    options.time = {timeMode_.value(), time_.get()};
    return options;
}

std::string VolumeSource::sourceStamp(const std::string& path,
                                      const VolumeReadOptions& options) const {
    return sourceReadStamp(path, options.time, "VolumeSource") + '\n' + options.field + '\n' +
           resolution_.toJson().dump();
}

void VolumeSource::setRegion(const std::optional<Bounds>& region) {
    if (region == region_)
        return;
    region_ = region;
    invalidate(InvalidationLevel::Output);
}

std::shared_ptr<const Volume> VolumeSource::wholeGrid() {
    const VolumeReadOptions options = readOptions();
    const std::string path = file_.resolve();
    const std::string stamp = sourceStamp(path, options);
    if (stamp == gridStamp_ && grid_)
        return grid_;
    gridStamp_.clear();
    series_ = {};
    grid_ = readVolumeGrid(path, options, "VolumeSource", gridInPart_);
    gridStamp_ = stamp;
    return grid_;
}

void VolumeSource::process() {
    const VolumeReadOptions options = readOptions();
    const std::string path = file_.resolve();
    // A new time that selects the step already read (an animated index between two steps)
    // keeps the volume, so nothing that reads it runs again.
    std::string stamp = sourceStamp(path, options);
    if (region_) {
        stamp +=
            "\nregion " + jsonText(Json::array({region_->min.x, region_->min.y, region_->min.z,
                                                region_->max.x, region_->max.y, region_->max.z}));
    }
    if (stamp == readStamp_ && volume_.getData())
        return;
    readStamp_.clear();
    if (!region_) {
        series_ = {};
        volume_.setData(readVolume(path, options, "VolumeSource", &series_));
        readStamp_ = stamp;
        return;
    }
    const std::shared_ptr<const Volume> grid = wholeGrid();
    // The voxels the box needs, one to spare; at least one voxel where the box misses the grid
    // (downstream processors need a volume; the renderer's clip box then casts none of it).
    VoxelBox box = grid->voxelsCovering(*region_, 1);
    box.lo = glm::clamp(box.lo, glm::ivec3(0), grid->dimensions - 1);
    box.hi = glm::max(box.lo, glm::min(box.hi, grid->dimensions - 1));
    std::shared_ptr<Volume> piece;
    if (!gridInPart_ && !grid->bytes.empty()) {
        // Read whole for the grid: cut the piece from it and keep only the geometry.
        piece = grid->cropped(box);
        auto geometry = std::make_shared<Volume>(*grid);
        geometry->bytes.clear();
        geometry->bytes.shrink_to_fit();
        grid_ = geometry;
        pieceInPart_ = false;
    } else {
        piece = readVolumePiece(path, options, "VolumeSource", box, pieceInPart_);
    }
    volume_.setData(std::move(piece));
    readStamp_ = stamp;
}

Json VolumeSource::statistics() const {
    Json j = Json::object();
    if (const auto& v = volume_.getData()) {
        j["dimensions"] = {v->dimensions.x, v->dimensions.y, v->dimensions.z};
        j["components"] = v->components;
        j["valueRange"] = {v->valueRange.x, v->valueRange.y};
        j["nonFiniteVoxels"] = v->nonFiniteCount;
        if (v->piece) {
            const VolumePiece& p = *v->piece;
            j["piece"] = {{"offset", {p.offset.x, p.offset.y, p.offset.z}},
                          {"dimensions", {v->dimensions.x, v->dimensions.y, v->dimensions.z}},
                          {"wholeDimensions",
                           {p.wholeDimensions.x, p.wholeDimensions.y, p.wholeDimensions.z}},
                          {"readInPart", pieceInPart_},
                          {"bytes", v->bytes.size()}};
        }
    }
    if (series_.steps > 0) {
        j["series"] = {{"steps", series_.steps},
                       {"step", series_.step},
                       {"time", series_.time},
                       {"file", series_.file}};
    }
    return j;
}

}  // namespace strata
