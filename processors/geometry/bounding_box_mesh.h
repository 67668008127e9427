#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata {

// The edges of a volume's grid box as thin square beams: shows where a volume sits in the
// world (in its own orientation) before anything inside it is rendered.
class BoundingBoxMesh : public Processor {
public:
    explicit BoundingBoxMesh(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;

private:
    FloatProperty thickness_;
    ColorProperty color_;
    VolumeInport volume_;
    MeshOutport mesh_;
};

// Appends an axis-aligned box [lo, hi] with flat per-face normals (24 vertices, 12 triangles).
void appendBox(Mesh& mesh, const glm::dvec3& lo, const glm::dvec3& hi);

}  // namespace strata
