#pragma once

#include "core/processor.h"
#include "data/data_properties.h"
#include "data/roles.h"
#include "ports/mesh_port.h"

namespace strata {

// Sets how a mesh looks: material colour, opacity (below 1 the mesh is transparent and goes
// into the A-buffer), or colours from its vertex colours or its scalar through a colour map.
class MeshAppearance : public Processor, public PieceRole {
public:
    explicit MeshAppearance(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;

    // Pointwise: a piece of a mesh is styled as the whole would be (PieceRole).
    Processor& processor() override { return *this; }

private:
    ColorProperty color_;
    FloatProperty opacity_;
    enum class ColorBy { Material, VertexColors, Scalar };
    EnumProperty<ColorBy> colorBy_;
    TransferFunctionProperty scalarMap_;
    MeshInport input_;
    MeshOutport output_;
};

}  // namespace strata
