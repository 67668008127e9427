#pragma once

#include "algorithm/ribbon.h"
#include "core/processor.h"
#include "ports/mesh_port.h"
#include "ports/molecule_port.h"

namespace strata {

// Backbone cartoon of a protein (algorithm/ribbon.h): a Catmull-Rom spline through the alpha
// carbons, oriented by the peptide planes; wide flat ribbons for helices and sheets (with
// arrowheads at strand ends), thin tubes for coils; vertex colours by secondary structure or by
// chain. The mesh is opaque; MeshAppearance makes it transparent (colorBy vertexColors keeps
// these colours).
class RibbonMesh : public Processor {
public:
    explicit RibbonMesh(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override { return statistics_; }

private:
    IntProperty segments_;
    IntProperty profileSides_;
    FloatProperty helixWidth_;
    FloatProperty sheetWidth_;
    FloatProperty thickness_;
    FloatProperty coilRadius_;
    BoolProperty arrows_;
    EnumProperty<RibbonSettings::ColorBy> colorBy_;
    ColorProperty helixColor_;
    ColorProperty sheetColor_;
    ColorProperty coilColor_;
    MoleculeInport input_;
    MeshOutport output_;
    Json statistics_ = Json::object();
};

}  // namespace strata
