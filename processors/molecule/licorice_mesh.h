#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"
#include "ports/molecule_port.h"

namespace strata {

struct LicoriceSettings {
    double radius = 0.25;        // Å, of bonds and atom spheres alike
    int sides = 12;              // around each bond cylinder
    int sphereSubdivisions = 2;  // icosphere levels: 20 * 4^n triangles per atom
};

// The licorice representation: every bond is a cylinder split at its middle, each half in the
// CPK colour of its atom; every atom is a sphere of the same radius, which caps the cylinders.
//
// Each bond tube and each sphere is a closed surface on its own (the tube's ends are closed
// by flat disks at the atom centres, hidden inside the spheres), wound counter-clockwise seen
// from outside, so the mesh has a well-defined inside and outward normals. Vertices are
// duplicated where normals or colours change (disk rims, the colour split); their positions
// are bit-identical, so welding by position gives a watertight mesh.
class LicoriceMesh : public Processor {
public:
    explicit LicoriceMesh(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override { return statistics_; }

    static std::shared_ptr<Mesh> build(const Molecule& molecule, const LicoriceSettings& settings);
    // Triangles per atom sphere and per bond for the given settings.
    static std::size_t sphereTriangles(int subdivisions);
    static std::size_t bondTriangles(int sides);

private:
    FloatProperty radius_;
    IntProperty sides_;
    IntProperty sphereSubdivisions_;
    MoleculeInport input_;
    MeshOutport output_;
    Json statistics_ = Json::object();
};

}  // namespace strata
