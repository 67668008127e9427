#include "ribbon.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace strata {
namespace {

// A unit vector perpendicular to `axis` (for frames nothing else orients).
glm::dvec3 anyPerpendicular(const glm::dvec3& axis) {
    const glm::dvec3 a = glm::abs(axis);
    const glm::dvec3 helper = a.x <= a.y && a.x <= a.z ? glm::dvec3(1, 0, 0)
                              : a.y <= a.z             ? glm::dvec3(0, 1, 0)
                                                       : glm::dvec3(0, 0, 1);
    return glm::normalize(glm::cross(axis, helper));
}

// One cross-section along the spline.
struct Section {
    glm::dvec3 center{0.0};
    glm::dvec3 tangent{0.0, 0.0, 1.0};  // unit
    glm::dvec3 side{1.0, 0.0, 0.0};     // unit, perpendicular to tangent: the ellipse's a axis
    double a = 0.0, b = 0.0;            // semi-axes along side and along tangent x side
    glm::vec3 color{1.0f};
    // The section just before this one sits at the same place with another profile (the back
    // of an arrowhead): the two are joined by a flat band facing backwards.
    bool stepFromPrevious = false;
};

struct Profile {
    double a, b;
};

class RibbonBuilder {
public:
    RibbonBuilder(const RibbonSettings& s, Mesh& mesh) : s_(s), mesh_(mesh) {
        const int n = s.profileSides;
        for (int j = 0; j < n; ++j) {
            const double theta = 2.0 * std::numbers::pi * j / n;
            // Exact zeros at the quarter turns, so that profiles of equal thickness share their
            // top and bottom points bit for bit (the arrowhead's back relies on it).
            const double c = std::cos(theta), sn = std::sin(theta);
            cos_.push_back(std::abs(c) < 1e-12 ? 0.0 : c);
            sin_.push_back(std::abs(sn) < 1e-12 ? 0.0 : sn);
        }
    }

    void piece(const std::vector<BackboneResidue>& residues, const glm::vec3& chainColour) {
        const std::vector<Section> sections = sample(residues, chainColour);
        tube(sections);
    }

private:
    Profile target(const std::vector<BackboneResidue>& r, std::size_t i) const {
        switch (r[i].structure) {
            case ResidueStructure::Helix:
                return {0.5 * s_.helixWidth, 0.5 * s_.thickness};
            case ResidueStructure::Sheet:
                // A strand's last residue is the arrow's tip, as narrow as the coil.
                if (s_.arrows && isStrandEnd(r, i) && !isStrandStart(r, i)) {
                    return {s_.coilRadius, 0.5 * s_.thickness};
                }
                return {0.5 * s_.sheetWidth, 0.5 * s_.thickness};
            case ResidueStructure::Coil:
                break;
        }
        return {s_.coilRadius, s_.coilRadius};
    }
    static bool isStrandEnd(const std::vector<BackboneResidue>& r, std::size_t i) {
        return r[i].structure == ResidueStructure::Sheet &&
               (i + 1 == r.size() || r[i + 1].strand != r[i].strand);
    }
    static bool isStrandStart(const std::vector<BackboneResidue>& r, std::size_t i) {
        return r[i].structure == ResidueStructure::Sheet &&
               (i == 0 || r[i - 1].strand != r[i].strand);
    }
    // Interval i runs from residue i to i + 1 and holds the arrowhead when i + 1 is the tip.
    bool isArrowhead(const std::vector<BackboneResidue>& r, std::size_t i) const {
        return s_.arrows && r[i].structure == ResidueStructure::Sheet && isStrandEnd(r, i + 1) &&
               r[i + 1].strand == r[i].strand;
    }
    Profile profile(const std::vector<BackboneResidue>& r, std::size_t i, double t) const {
        const Profile p0 = target(r, i), p1 = target(r, i + 1);
        if (isArrowhead(r, i)) {
            // Linear from the arrow's full width at its back to the tip.
            const double back = 0.5 * kArrowWidthFactor * s_.sheetWidth;
            return {back + (p1.a - back) * t, p0.b};
        }
        const double w = t * t * (3.0 - 2.0 * t);  // smoothstep: no kink at either residue
        return {p0.a + (p1.a - p0.a) * w, p0.b + (p1.b - p0.b) * w};
    }
    glm::vec3 structureColor(ResidueStructure kind) const {
        switch (kind) {
            case ResidueStructure::Helix:
                return s_.helixColor;
            case ResidueStructure::Sheet:
                return s_.sheetColor;
            case ResidueStructure::Coil:
                break;
        }
        return s_.coilColor;
    }

    std::vector<Section> sample(const std::vector<BackboneResidue>& r,
                                const glm::vec3& chainColour) const {
        const std::size_t n = r.size();
        // Control points: alpha carbons, smoothed inside strands.
        std::vector<glm::dvec3> p(n);
        for (std::size_t i = 0; i < n; ++i) {
            p[i] = r[i].alpha;
            if (i > 0 && i + 1 < n && r[i].structure == ResidueStructure::Sheet &&
                r[i - 1].strand == r[i].strand && r[i + 1].strand == r[i].strand) {
                p[i] = 0.25 * r[i - 1].alpha + 0.5 * r[i].alpha + 0.25 * r[i + 1].alpha;
            }
        }
        const std::vector<glm::dvec3> raw = peptideOrientations(r);
        std::vector<glm::dvec3> d = raw;
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 sum =
                raw[i > 0 ? i - 1 : 0] + 2.0 * raw[i] + raw[std::min(i + 1, n - 1)];
            if (glm::length(sum) > 1e-9)
                d[i] = glm::normalize(sum);
        }
        // Phantom end points continue the first and last intervals straight on.
        const auto point = [&](long k) {
            if (k < 0)
                return 2.0 * p[0] - p[1];
            if (k >= static_cast<long>(n))
                return 2.0 * p[n - 1] - p[n - 2];
            return p[static_cast<std::size_t>(k)];
        };

        std::vector<Section> out;
        const int segments = s_.segmentsPerResidue;
        glm::dvec3 previousSide(0.0);
        const auto emit = [&](std::size_t i, double t, Profile prof, bool step) {
            const long k = static_cast<long>(i);
            Section sec;
            sec.center = uniformBSpline(point(k - 1), point(k), point(k + 1), point(k + 2), t);
            glm::dvec3 tangent =
                uniformBSplineTangent(point(k - 1), point(k), point(k + 1), point(k + 2), t);
            const double tl = glm::length(tangent);
            sec.tangent = tl > 1e-12 ? tangent / tl
                                     : (out.empty() ? glm::dvec3(0, 0, 1) : out.back().tangent);
            const std::size_t j = std::min(i + 1, n - 1);
            // d[i] belongs to the peptide plane between residues i and i + 1, so it is
            // reached half-way along the interval.
            glm::dvec3 guide = t < 0.5 ? (0.5 - t) * d[i > 0 ? i - 1 : 0] + (0.5 + t) * d[i]
                                       : (1.5 - t) * d[i] + (t - 0.5) * d[j];
            guide -= glm::dot(guide, sec.tangent) * sec.tangent;
            const double gl = glm::length(guide);
            if (gl > 1e-6) {
                sec.side = guide / gl;
            } else if (glm::dot(previousSide, previousSide) > 0.0) {
                // Parallel transport of the last good side vector.
                glm::dvec3 side = previousSide - glm::dot(previousSide, sec.tangent) * sec.tangent;
                sec.side =
                    glm::length(side) > 1e-9 ? glm::normalize(side) : anyPerpendicular(sec.tangent);
            } else {
                sec.side = anyPerpendicular(sec.tangent);
            }
            if (glm::dot(sec.side, previousSide) < 0.0)
                sec.side = -sec.side;
            previousSide = sec.side;
            sec.a = prof.a;
            sec.b = prof.b;
            const std::size_t nearest = t < 0.5 ? i : j;
            sec.color = s_.colorBy == RibbonSettings::ColorBy::Chain
                            ? chainColour
                            : structureColor(r[nearest].structure);
            sec.stepFromPrevious = step;
            out.push_back(sec);
        };
        for (std::size_t i = 0; i + 1 < n; ++i) {
            for (int k = 0; k < segments; ++k) {
                const double t = double(k) / segments;
                if (k == 0 && isArrowhead(r, i) && i > 0) {
                    // The arrow's back: the incoming profile, then a step out to full width.
                    emit(i, 0.0, profile(r, i - 1, 1.0), false);
                    emit(i, 0.0, profile(r, i, 0.0), true);
                } else {
                    emit(i, t, profile(r, i, t), false);
                }
            }
        }
        emit(n - 2, 1.0, profile(r, n - 2, 1.0), false);
        return out;
    }

    unsigned vertex(const glm::vec3& p, const glm::vec3& normal, const glm::vec3& color) {
        mesh_.positions.push_back(p);
        mesh_.normals.push_back(normal);
        mesh_.colors.emplace_back(color, 1.0f);
        return static_cast<unsigned>(mesh_.positions.size() - 1);
    }

    void tube(const std::vector<Section>& sections) {
        const auto sides = static_cast<unsigned>(s_.profileSides);
        // Ring positions, computed once per section so that sides, disks and bands share them
        // bit for bit.
        std::vector<std::vector<glm::vec3>> rings(sections.size());
        for (std::size_t k = 0; k < sections.size(); ++k) {
            const Section& sec = sections[k];
            const glm::dvec3 up = glm::cross(sec.tangent, sec.side);
            for (unsigned j = 0; j < sides; ++j) {
                rings[k].emplace_back(sec.center + sec.a * cos_[j] * sec.side +
                                      sec.b * sin_[j] * up);
            }
        }
        const auto ringNormals = [&](const Section& sec) {
            const glm::dvec3 up = glm::cross(sec.tangent, sec.side);
            std::vector<glm::vec3> normals;
            for (unsigned j = 0; j < sides; ++j) {
                // Gradient of the ellipse (x/a)^2 + (y/b)^2.
                normals.emplace_back(
                    glm::normalize(cos_[j] / sec.a * sec.side + sin_[j] / sec.b * up));
            }
            return normals;
        };
        // Quads between two rings; counter-clockwise seen from outside because each ring runs
        // counter-clockwise about the tangent.
        const auto band =
            [&](const std::vector<glm::vec3>& from, const std::vector<glm::vec3>& fromNormals,
                const std::vector<glm::vec3>& to, const std::vector<glm::vec3>& toNormals,
                const glm::vec3& fromColor, const glm::vec3& toColor) {
                const auto base = static_cast<unsigned>(mesh_.positions.size());
                for (unsigned j = 0; j < sides; ++j)
                    vertex(from[j], fromNormals[j], fromColor);
                for (unsigned j = 0; j < sides; ++j)
                    vertex(to[j], toNormals[j], toColor);
                for (unsigned j = 0; j < sides; ++j) {
                    const unsigned j1 = (j + 1) % sides;
                    // Quad a b c d, split along its shorter diagonal: where the frame twists
                    // between two sections the quad is far from planar, and the longer diagonal
                    // would fold it.
                    const unsigned a = base + j, b = base + j1, c = base + sides + j1,
                                   d = base + sides + j;
                    const auto& p = mesh_.positions;
                    const bool acShorter = glm::distance(p[a], p[c]) <= glm::distance(p[b], p[d]);
                    const std::array<glm::uvec3, 2> tris =
                        acShorter ? std::array{glm::uvec3(a, b, c), glm::uvec3(a, c, d)}
                                  : std::array{glm::uvec3(a, b, d), glm::uvec3(b, c, d)};
                    for (const glm::uvec3& t : tris) {
                        // Where the two rings share a point (the arrowhead's back at its top and
                        // bottom), the quad is a triangle.
                        if (p[t.x] != p[t.y] && p[t.y] != p[t.z] && p[t.x] != p[t.z])
                            mesh_.triangles.push_back(t);
                    }
                }
            };
        const auto disk = [&](const Section& sec, const std::vector<glm::vec3>& rim,
                              bool facingTangent) {
            const glm::vec3 normal(facingTangent ? sec.tangent : -sec.tangent);
            const unsigned c = vertex(glm::vec3(sec.center), normal, sec.color);
            for (unsigned j = 0; j < sides; ++j)
                vertex(rim[j], normal, sec.color);
            for (unsigned j = 0; j < sides; ++j) {
                const unsigned p0 = c + 1 + j, p1 = c + 1 + (j + 1) % sides;
                mesh_.triangles.push_back(facingTangent ? glm::uvec3(c, p0, p1)
                                                        : glm::uvec3(c, p1, p0));
            }
        };

        disk(sections.front(), rings.front(), false);
        std::vector<glm::vec3> previousNormals = ringNormals(sections.front());
        for (std::size_t k = 1; k < sections.size(); ++k) {
            const Section& sec = sections[k];
            const std::vector<glm::vec3> normals = ringNormals(sec);
            if (sec.stepFromPrevious) {
                const std::vector<glm::vec3> back(sides, glm::vec3(-sec.tangent));
                band(rings[k - 1], back, rings[k], back, sections[k - 1].color, sec.color);
            } else {
                band(rings[k - 1], previousNormals, rings[k], normals, sections[k - 1].color,
                     sec.color);
            }
            previousNormals = normals;
        }
        disk(sections.back(), rings.back(), true);
    }

    const RibbonSettings& s_;
    Mesh& mesh_;
    std::vector<double> cos_, sin_;
};

}  // namespace

std::vector<std::vector<BackboneResidue>> extractBackbone(const Molecule& molecule) {
    std::vector<std::vector<BackboneResidue>> pieces;
    std::vector<BackboneResidue> current;
    const auto flush = [&] {
        if (current.size() >= 2)
            pieces.push_back(std::move(current));
        current.clear();
    };
    // Atoms of one residue are consecutive in PDB files; a residue starts where the residue
    // identity changes.
    std::size_t i = 0;
    const auto& atoms = molecule.atoms;
    while (i < atoms.size()) {
        const Atom& first = atoms[i];
        const ResidueId id{first.chain, first.residueNumber, first.insertionCode};
        std::size_t end = i;
        const Atom* alpha = nullptr;
        const Atom* oxygen = nullptr;
        while (end < atoms.size() && atoms[end].chain == id.chain &&
               atoms[end].residueNumber == id.number &&
               atoms[end].insertionCode == id.insertionCode) {
            const Atom& a = atoms[end];
            if (a.name == "CA" && a.element == "C")
                alpha = &a;
            if (a.name == "O" && a.element == "O")
                oxygen = &a;
            ++end;
        }
        i = end;
        if (!alpha)
            continue;
        BackboneResidue r;
        r.id = id;
        r.alpha = alpha->position;
        if (oxygen) {
            r.hasOxygen = true;
            r.oxygen = oxygen->position;
        }
        for (std::size_t k = 0; k < molecule.structures.size(); ++k) {
            const SecondaryStructure& s = molecule.structures[k];
            if (!s.contains(id))
                continue;
            r.structure = s.kind == SecondaryStructure::Kind::Helix ? ResidueStructure::Helix
                                                                    : ResidueStructure::Sheet;
            r.strand = s.kind == SecondaryStructure::Kind::Sheet ? static_cast<int>(k) : -1;
            break;
        }
        if (!current.empty() &&
            (current.back().id.chain != id.chain ||
             glm::distance(current.back().alpha, r.alpha) > kMaxAlphaDistance)) {
            flush();
        }
        current.push_back(r);
    }
    flush();
    return pieces;
}

std::vector<glm::dvec3> peptideOrientations(const std::vector<BackboneResidue>& residues) {
    const std::size_t n = residues.size();
    std::vector<glm::dvec3> d(n, glm::dvec3(0.0));
    bool havePrevious = false;
    for (std::size_t i = 0; i < n; ++i) {
        glm::dvec3 v(0.0);
        bool valid = false;
        if (i + 1 < n && residues[i].hasOxygen) {
            const glm::dvec3 a = residues[i + 1].alpha - residues[i].alpha;
            const glm::dvec3 b = residues[i].oxygen - residues[i].alpha;
            v = glm::cross(glm::cross(a, b), a);
            const double len = glm::length(v);
            valid = len > 1e-9 * glm::dot(a, a) * glm::length(b) && len > 0.0;
            if (valid)
                v /= len;
        }
        if (!valid) {
            if (havePrevious) {
                v = d[i - 1];
            } else {
                // No plane yet: any direction perpendicular to the first alpha-alpha step.
                const glm::dvec3 a =
                    n > 1 ? residues[1].alpha - residues[0].alpha : glm::dvec3(0, 0, 1);
                v = anyPerpendicular(glm::length(a) > 0.0 ? glm::normalize(a)
                                                          : glm::dvec3(0, 0, 1));
            }
        }
        if (havePrevious && glm::dot(v, d[i - 1]) < 0.0)
            v = -v;
        d[i] = v;
        havePrevious = true;
    }
    return d;
}

glm::dvec3 uniformBSpline(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                          const glm::dvec3& p3, double t) {
    const double s = 1.0 - t, t2 = t * t, t3 = t2 * t;
    return (s * s * s * p0 + (3.0 * t3 - 6.0 * t2 + 4.0) * p1 +
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) * p2 + t3 * p3) /
           6.0;
}

glm::dvec3 uniformBSplineTangent(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                                 const glm::dvec3& p3, double t) {
    const double s = 1.0 - t, t2 = t * t;
    return (-3.0 * s * s * p0 + (9.0 * t2 - 12.0 * t) * p1 + (-9.0 * t2 + 6.0 * t + 3.0) * p2 +
            3.0 * t2 * p3) /
           6.0;
}

glm::vec3 chainColor(std::size_t chainIndex) {
    static constexpr std::array<glm::vec3, 8> kPalette = {
        glm::vec3(0.12f, 0.38f, 0.85f), glm::vec3(0.85f, 0.35f, 0.05f),
        glm::vec3(0.15f, 0.65f, 0.20f), glm::vec3(0.80f, 0.10f, 0.50f),
        glm::vec3(0.55f, 0.35f, 0.85f), glm::vec3(0.10f, 0.70f, 0.70f),
        glm::vec3(0.85f, 0.75f, 0.10f), glm::vec3(0.60f, 0.60f, 0.60f)};
    return kPalette[chainIndex % kPalette.size()];
}

std::shared_ptr<Mesh> buildRibbon(const Molecule& molecule, const RibbonSettings& settings) {
    auto mesh = std::make_shared<Mesh>();
    RibbonBuilder builder(settings, *mesh);
    std::vector<char> chains;
    for (const auto& piece : extractBackbone(molecule)) {
        const char chain = piece.front().id.chain;
        auto it = std::find(chains.begin(), chains.end(), chain);
        if (it == chains.end())
            it = chains.insert(chains.end(), chain);
        builder.piece(piece, chainColor(static_cast<std::size_t>(it - chains.begin())));
    }
    return mesh;
}

}  // namespace strata
