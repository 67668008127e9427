#include "volume_source.h"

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

void VolumeSource::process() {
    VolumeReadOptions options;
    options.field = field_.get();
    options.resolution = resolution_.get();
    options.time = {timeMode_.value(), time_.get()};
    const std::string path = file_.resolve();
    // A new time that selects the step already read (an animated index between two steps)
    // keeps the volume, so nothing that reads it runs again.
    const std::string stamp = sourceReadStamp(path, options.time, "VolumeSource") + '\n' +
                              options.field + '\n' + resolution_.toJson().dump();
    if (stamp == readStamp_ && volume_.getData())
        return;
    readStamp_.clear();
    series_ = {};
    volume_.setData(readVolume(path, options, "VolumeSource", &series_));
    readStamp_ = stamp;
}

Json VolumeSource::statistics() const {
    Json j = Json::object();
    if (const auto& v = volume_.getData()) {
        j["dimensions"] = {v->dimensions.x, v->dimensions.y, v->dimensions.z};
        j["components"] = v->components;
        j["valueRange"] = {v->valueRange.x, v->valueRange.y};
        j["nonFiniteVoxels"] = v->nonFiniteCount;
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
