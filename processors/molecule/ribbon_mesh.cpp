#include "ribbon_mesh.h"

#include "algorithm/ribbon.h"

namespace strata {

const ProcessorInfo& RibbonMesh::processorInfo() {
    static const ProcessorInfo info{
        "RibbonMesh", "Ribbon Mesh", "Molecule",
        "Backbone ribbons of a protein: a smooth spline through the alpha carbons oriented by the "
        "peptide planes, flat ribbons for HELIX and SHEET residues (arrowheads at strand ends), "
        "thin tubes for coils; coloured by secondary structure or chain."};
    return info;
}

RibbonMesh::RibbonMesh(std::string identifier)
    : Processor(std::move(identifier)),
      segments_("segments", "Segments per residue", 8, 2, 32,
                "Spline samples between consecutive alpha carbons"),
      profileSides_("profileSides", "Profile sides", 12, 4, 64,
                    "Points around the elliptic cross-section"),
      helixWidth_("helixWidth", "Helix width", 2.0, 0.1, 10.0, "Å, of helix ribbons"),
      sheetWidth_("sheetWidth", "Sheet width", 2.0, 0.1, 10.0,
                  "Å, of strand ribbons (arrowheads are 1.5 times as wide)"),
      thickness_("thickness", "Thickness", 0.4, 0.02, 5.0, "Å, of helix and strand ribbons"),
      coilRadius_("coilRadius", "Coil radius", 0.3, 0.02, 5.0, "Å, of the tube through coils"),
      arrows_("arrows", "Arrows", true, "End each sheet strand in an arrowhead"),
      colorBy_(
          "colorBy", "Colour by",
          {{RibbonSettings::ColorBy::SecondaryStructure, "secondaryStructure"},
           {RibbonSettings::ColorBy::Chain, "chain"}},
          RibbonSettings::ColorBy::SecondaryStructure,
          "secondaryStructure: helix, sheet and coil colours below; chain: one colour per chain"),
      helixColor_("helixColor", "Helix colour", {0.80, 0.10, 0.15}, "Linear RGB"),
      sheetColor_("sheetColor", "Sheet colour", {0.90, 0.70, 0.05}, "Linear RGB"),
      coilColor_("coilColor", "Coil colour", {0.70, 0.70, 0.70}, "Linear RGB"),
      input_("input", "The molecule (atoms named CA and O, HELIX/SHEET records)"),
      output_("output", "The ribbon mesh with vertex colours, opaque") {
    addProperty(segments_);
    addProperty(profileSides_);
    addProperty(helixWidth_);
    addProperty(sheetWidth_);
    addProperty(thickness_);
    addProperty(coilRadius_);
    addProperty(arrows_);
    addProperty(colorBy_);
    addProperty(helixColor_);
    addProperty(sheetColor_);
    addProperty(coilColor_);
    addPort(input_);
    addPort(output_);
}

void RibbonMesh::process() {
    const auto molecule = input_.getData();
    RibbonSettings s;
    s.segmentsPerResidue = segments_.get();
    s.profileSides = profileSides_.get();
    s.helixWidth = helixWidth_.get();
    s.sheetWidth = sheetWidth_.get();
    s.thickness = thickness_.get();
    s.coilRadius = coilRadius_.get();
    s.arrows = arrows_.get();
    s.colorBy = colorBy_.value();
    s.helixColor = glm::vec3(helixColor_.get());
    s.sheetColor = glm::vec3(sheetColor_.get());
    s.coilColor = glm::vec3(coilColor_.get());
    const auto pieces = extractBackbone(*molecule);
    if (pieces.empty()) {
        throw Error("RibbonMesh: molecule '" + molecule->name +
                    "' has no backbone (no two consecutive residues with an alpha carbon 'CA')");
    }
    std::size_t residues = 0;
    for (const auto& p : pieces)
        residues += p.size();
    auto mesh = buildRibbon(*molecule, s);
    statistics_ = Json::object();
    statistics_["pieces"] = pieces.size();
    statistics_["residues"] = residues;
    statistics_["vertices"] = mesh->positions.size();
    statistics_["triangles"] = mesh->triangles.size();
    output_.setData(std::move(mesh));
}

}  // namespace strata
