#include "volume_source.h"

#include "io/volume_reader.h"

namespace strata {

const ProcessorInfo& VolumeSource::processorInfo() {
    static const ProcessorInfo info{
        "VolumeSource", "Volume Source", "Data Input",
        "Reads a scalar or vector volume (VTK .vtk/.vti, MetaImage .mha/.mhd, OpenDX .dx, "
        "Gaussian .cube, NRRD .nrrd/.nhdr) and the named array; NaN/Inf voxels are counted and "
        "treated as empty."};
    return info;
}

VolumeSource::VolumeSource(std::string identifier)
    : Processor(std::move(identifier)),
      file_("file", "File", "Volume file, relative to the workspace or on the data search path",
            volumeExtensions()),
      field_("field", "Field", "",
             "Array to read (VTK point data, an OpenDX array, a cube orbital 'mo<n>'); empty "
             "takes the active scalars or the first array"),
      volume_("volume", "The volume in world coordinates") {
    addProperty(file_);
    addProperty(field_);
    addPort(volume_);
}

void VolumeSource::process() { volume_.setData(readVolume(file_.resolve(), field_.get())); }

Json VolumeSource::statistics() const {
    Json j = Json::object();
    if (const auto& v = volume_.getData()) {
        j["dimensions"] = {v->dimensions.x, v->dimensions.y, v->dimensions.z};
        j["components"] = v->components;
        j["valueRange"] = {v->valueRange.x, v->valueRange.y};
        j["nonFiniteVoxels"] = v->nonFiniteCount;
    }
    return j;
}

}  // namespace strata
