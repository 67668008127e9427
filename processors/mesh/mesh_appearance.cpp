#include "mesh_appearance.h"

namespace strata {

const ProcessorInfo& MeshAppearance::processorInfo() {
    static const ProcessorInfo info{
        "MeshAppearance", "Mesh Appearance", "Geometry",
        "Sets a mesh's colour and opacity, or colours it by its vertex colours or by its scalar "
        "through a colour map."};
    return info;
}

static TransferFunction greyRamp() {
    TransferFunction tf;
    tf.range = {0.0, 1.0};
    tf.points = {{0.0, {0.0, 0.0, 0.0, 1.0}}, {1.0, {1.0, 1.0, 1.0, 1.0}}};
    return tf;
}

MeshAppearance::MeshAppearance(std::string identifier)
    : Processor(std::move(identifier)),
      color_("color", "Colour", {0.8, 0.8, 0.8}, "Material colour (linear RGB)"),
      opacity_("opacity", "Opacity", 1.0, 0.0, 1.0,
               "1 is opaque; below 1 the mesh's fragments are blended in depth order"),
      colorBy_("colorBy", "Colour by",
               {{ColorBy::Material, "material"},
                {ColorBy::VertexColors, "vertexColors"},
                {ColorBy::Scalar, "scalar"}},
               ColorBy::Material,
               "material: the colour above; vertexColors: the file's colours; scalar: the "
               "mesh's scalar through the colour map"),
      scalarMap_("scalarMap", "Colour map", greyRamp(),
                 "Maps the mesh's scalar to colour (its alpha is ignored; opacity is above)"),
      input_("input", "The mesh to style"),
      output_("output", "The same geometry with the new appearance") {
    addProperty(color_);
    addProperty(opacity_);
    addProperty(colorBy_);
    addProperty(scalarMap_);
    addPort(input_);
    addPort(output_);
}

void MeshAppearance::process() {
    const Mesh& in = *input_.getData();
    auto mesh = std::make_shared<Mesh>(in);  // shares the input's arrays (SharedVector)
    mesh->color = glm::vec3(color_.get());
    mesh->opacity = static_cast<float>(opacity_.get());
    const ColorBy by = colorBy_.value();
    if (by == ColorBy::Material) {
        mesh->colors.clear();
    } else if (by == ColorBy::VertexColors) {
        if (mesh->colors.empty()) {
            throw Error(
                "MeshAppearance: colorBy is 'vertexColors' but the mesh has no vertex colours");
        }
    } else {
        if (mesh->scalars.empty()) {
            throw Error(
                "MeshAppearance: colorBy is 'scalar' but the mesh has no scalar values "
                "(set MeshSource.scalarField)");
        }
        std::vector<glm::vec4> colors(in.scalars.size());
        for (std::size_t i = 0; i < colors.size(); ++i)
            colors[i] = glm::vec4(glm::vec3(scalarMap_.get().sample(in.scalars[i])), 1.0f);
        mesh->colors = std::move(colors);
    }
    output_.setData(std::move(mesh));
}

}  // namespace strata
