#pragma once

#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "data/mesh.h"
#include "data/molecule.h"

namespace strata {

enum class ResidueStructure { Coil, Helix, Sheet };

// One amino acid of a backbone trace: its alpha carbon, the carbonyl oxygen when the file has
// it, and its secondary structure from the HELIX/SHEET records.
struct BackboneResidue {
    ResidueId id;
    glm::dvec3 alpha{0.0};
    bool hasOxygen = false;
    glm::dvec3 oxygen{0.0};
    ResidueStructure structure = ResidueStructure::Coil;
    int strand = -1;  // index of the SHEET record (strand) it belongs to, or -1
};

// The continuous pieces of the backbone: residues with an alpha carbon (atom "CA" of element
// C, so calcium ions are not mistaken for one), in file order, split where the chain changes
// or consecutive alpha carbons are more than kMaxAlphaDistance apart (a gap in the model).
// Pieces of fewer than two residues are left out (no spline goes through one point).
constexpr double kMaxAlphaDistance = 4.2;  // Å; bonded neighbours are 3.8 Å apart
std::vector<std::vector<BackboneResidue>> extractBackbone(const Molecule& molecule);

// Per residue, the unit vector in its peptide plane perpendicular to the alpha-alpha
// direction, towards the carbonyl oxygen (Carson & Bugg 1986):
//     a = CA[i+1] - CA[i],  b = O[i] - CA[i],  d = (a x b) x a.
// Successive peptide planes in a sheet alternate by about 180 degrees; a vector pointing away
// from its predecessor (d[i] . d[i-1] < 0) is flipped, so the ribbon does not twist through
// itself. Residues without an oxygen (or with a degenerate plane) and the last residue take
// the previous residue's vector.
std::vector<glm::dvec3> peptideOrientations(const std::vector<BackboneResidue>& residues);

// One span of the uniform cubic B-spline with control points p0..p3 (t in [0, 1]; it starts
// at (p0 + 4 p1 + p2) / 6), and its derivative with respect to t.
glm::dvec3 uniformBSpline(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                          const glm::dvec3& p3, double t);
glm::dvec3 uniformBSplineTangent(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                                 const glm::dvec3& p3, double t);

struct RibbonSettings {
    int segmentsPerResidue = 8;  // spline samples between two alpha carbons
    int profileSides = 12;       // points around the cross-section
    double helixWidth = 2.0;     // Å
    double sheetWidth = 2.0;     // Å
    double thickness = 0.4;      // Å, of helix and sheet ribbons
    double coilRadius = 0.3;     // Å, of the coil tube
    bool arrows = true;          // sheet strands end in an arrowhead 1.5 times as wide
    enum class ColorBy { SecondaryStructure, Chain } colorBy = ColorBy::SecondaryStructure;
    glm::vec3 helixColor{0.80f, 0.10f, 0.15f};
    glm::vec3 sheetColor{0.90f, 0.70f, 0.05f};
    glm::vec3 coilColor{0.70f, 0.70f, 0.70f};
};

constexpr double kArrowWidthFactor = 1.5;

// Per-chain colours for ColorBy::Chain (chain k of the file gets entry k mod 8).
glm::vec3 chainColor(std::size_t chainIndex);

// The cartoon of a protein backbone. A uniform cubic B-spline follows the alpha carbons (inside
// sheet strands their averages CA[i-1]/4 + CA[i]/2 + CA[i+1]/4, which take out the pleat);
// mirrored phantom points make it start and end exactly at the first and last. Its frame is
// the tangent and the peptide orientation (smoothed with weights 1-2-1 over neighbouring
// residues, interpolated between the peptide planes' centres) made perpendicular to it.
//
// Why a B-spline rather than Catmull-Rom: Catmull-Rom interpolates the alpha carbons, but in
// the tight 3-10 helices of 1CA2 its curvature peaks at about 1.5 / Å at every control point,
// and a 2 Å wide ribbon whose width direction has a component along that curvature folds
// through itself (194 inverted triangle corners at the default tessellation). The B-spline is
// C2 and smooths those peaks away, at the price of passing beside the alpha carbons (by
// (CA[i-1] - 2 CA[i] + CA[i+1]) / 6, most in helices; see docs/molecules.md).
//
// The cross-section is an ellipse: wide and flat (width x thickness) for helices and sheets,
// round (coil radius) for coils, blended smoothly over the residue next to a change; strands
// end in an arrowhead whose tip narrows to the coil radius.
//
// Each backbone piece is one closed tube (flat disks close its ends; the arrowhead's back is a
// flat band), wound counter-clockwise seen from outside, with outward normals. Vertices are
// duplicated where normals change (disks, bands); their positions are bit-identical.
std::shared_ptr<Mesh> buildRibbon(const Molecule& molecule, const RibbonSettings& settings);

}  // namespace strata
