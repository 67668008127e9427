#include "bounding_box_mesh.h"

namespace strata {

const ProcessorInfo& BoundingBoxMesh::processorInfo() {
    static const ProcessorInfo info{
        "BoundingBoxMesh", "Bounding Box Mesh", "Geometry",
        "The 12 edges of a volume's grid box as thin beams, in the volume's own frame."};
    return info;
}

BoundingBoxMesh::BoundingBoxMesh(std::string identifier)
    : Processor(std::move(identifier)),
      thickness_("thickness", "Thickness", 0.005, 1e-5, 0.25,
                 "Beam width as a fraction of the box diagonal"),
      color_("color", "Colour", {1.0, 1.0, 1.0}, "Material colour (linear RGB)"),
      volume_("volume", "The volume whose box is drawn"),
      mesh_("mesh", "The box edges") {
    addProperty(thickness_);
    addProperty(color_);
    addPort(volume_);
    addPort(mesh_);
}

void appendBox(Mesh& mesh, const glm::dvec3& lo, const glm::dvec3& hi) {
    // Each face: its normal axis and sign; corners walk counter-clockwise seen from outside.
    for (int axis = 0; axis < 3; ++axis) {
        for (int side = 0; side < 2; ++side) {
            const int u = (axis + 1) % 3;
            const int v = (axis + 2) % 3;
            glm::dvec3 normal(0.0);
            normal[axis] = side ? 1.0 : -1.0;
            const auto base = static_cast<unsigned>(mesh.positions.size());
            const double uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
            for (const auto& c : uv) {
                glm::dvec3 p;
                p[axis] = side ? hi[axis] : lo[axis];
                p[u] = c[0] ? hi[u] : lo[u];
                p[v] = c[1] ? hi[v] : lo[v];
                mesh.positions.emplace_back(p);
                mesh.normals.emplace_back(normal);
            }
            // (u, v, axis) is right-handed, so u -> v winds counter-clockwise about +axis.
            if (side) {
                mesh.triangles.push_back({base, base + 1, base + 2});
                mesh.triangles.push_back({base, base + 2, base + 3});
            } else {
                mesh.triangles.push_back({base, base + 2, base + 1});
                mesh.triangles.push_back({base, base + 3, base + 2});
            }
        }
    }
}

void BoundingBoxMesh::process() {
    const Volume& volume = *volume_.getData();
    const glm::dvec3 last = glm::dvec3(glm::max(volume.dimensions - 1, glm::ivec3(1)));
    const glm::dvec3 extent = last * volume.spacing;
    const double half = 0.5 * thickness_.get() * glm::length(extent);

    // Beams are built in a frame scaled to world units along the volume's axes, then rotated
    // by the volume's orientation, so they keep a square cross-section whatever the spacing.
    Mesh local;
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3;
        const int v = (axis + 2) % 3;
        for (int corner = 0; corner < 4; ++corner) {
            glm::dvec3 lo, hi;
            lo[axis] = -half;
            hi[axis] = extent[axis] + half;
            const double cu = (corner & 1) ? extent[u] : 0.0;
            const double cv = (corner & 2) ? extent[v] : 0.0;
            lo[u] = cu - half;
            hi[u] = cu + half;
            lo[v] = cv - half;
            hi[v] = cv + half;
            appendBox(local, lo, hi);
        }
    }
    auto mesh = std::make_shared<Mesh>();
    mesh->triangles = std::move(local.triangles);
    mesh->positions.reserve(local.positions.size());
    mesh->normals.reserve(local.normals.size());
    for (std::size_t i = 0; i < local.positions.size(); ++i) {
        mesh->positions.emplace_back(volume.origin +
                                     volume.orientation * glm::dvec3(local.positions[i]));
        mesh->normals.emplace_back(
            glm::normalize(volume.orientation * glm::dvec3(local.normals[i])));
    }
    mesh->color = glm::vec3(color_.get());
    mesh_.setData(std::move(mesh));
}

}  // namespace strata
