#pragma once
// Volumes made in code for the flow tests, and a processor that feeds one into a network.

#include <cstring>
#include <functional>
#include <map>
#include <memory>
#include <tuple>

#include "../../gl/render_fixture.h"  // MeshInput, VolumeInput
#include "core/network.h"
#include "core/processor.h"
#include "data/mesh.h"
#include "data/volume.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata::test {

// A float32 volume with `components` values per voxel from f(index position) (world = origin +
// index * spacing unless an orientation is given).
inline std::shared_ptr<Volume> makeVolume(glm::ivec3 dims, int components,
                                          const std::function<glm::dvec4(glm::dvec3)>& f,
                                          glm::dvec3 spacing = glm::dvec3(1.0),
                                          glm::dvec3 origin = glm::dvec3(0.0),
                                          glm::dmat3 orientation = glm::dmat3(1.0)) {
    auto v = std::make_shared<Volume>();
    v->dimensions = dims;
    v->components = components;
    v->format = VoxelFormat::Float32;
    v->spacing = spacing;
    v->origin = origin;
    v->orientation = orientation;
    v->fieldName = "test";
    std::vector<float> values;
    values.reserve(v->voxelCount() * static_cast<std::size_t>(components));
    for (int z = 0; z < dims.z; ++z) {
        for (int y = 0; y < dims.y; ++y) {
            for (int x = 0; x < dims.x; ++x) {
                const glm::dvec4 value = f(glm::dvec3(x, y, z));
                for (int c = 0; c < components; ++c)
                    values.push_back(static_cast<float>(value[c]));
            }
        }
    }
    v->bytes.resize(values.size() * sizeof(float));
    std::memcpy(v->bytes.data(), values.data(), v->bytes.size());
    v->updateStatistics();
    return v;
}

inline std::shared_ptr<Volume> makeScalarVolume(glm::ivec3 dims,
                                                const std::function<double(glm::dvec3)>& f,
                                                glm::dvec3 spacing = glm::dvec3(1.0),
                                                glm::dvec3 origin = glm::dvec3(0.0),
                                                glm::dmat3 orientation = glm::dmat3(1.0)) {
    return makeVolume(
        dims, 1, [&](glm::dvec3 p) { return glm::dvec4(f(p), 0, 0, 0); }, spacing, origin,
        orientation);
}

inline std::shared_ptr<Volume> makeVectorVolume(glm::ivec3 dims,
                                                const std::function<glm::dvec3(glm::dvec3)>& f,
                                                glm::dvec3 spacing = glm::dvec3(1.0),
                                                glm::dvec3 origin = glm::dvec3(0.0),
                                                glm::dmat3 orientation = glm::dmat3(1.0)) {
    return makeVolume(
        dims, 3, [&](glm::dvec3 p) { return glm::dvec4(f(p), 0); }, spacing, origin, orientation);
}

// How a triangle mesh is closed: edges counted over positions welded by exact equality (tube
// caps and welded iso vertices repeat positions with other normals).
struct EdgeCounts {
    std::size_t edges = 0;
    std::size_t notShared = 0;    // edges without exactly two triangles
    std::size_t notOpposite = 0;  // directed edges used twice: inconsistent orientation
    std::size_t degenerate = 0;   // triangles with repeated welded vertices
};

inline EdgeCounts countEdges(const Mesh& mesh) {
    std::map<std::tuple<float, float, float>, unsigned> ids;
    std::vector<unsigned> weld(mesh.positions.size());
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        const auto& p = mesh.positions[i];
        weld[i] = ids.emplace(std::make_tuple(p.x, p.y, p.z), static_cast<unsigned>(ids.size()))
                      .first->second;
    }
    std::map<std::pair<unsigned, unsigned>, int> undirected, directed;
    EdgeCounts counts;
    for (const auto& t : mesh.triangles) {
        const unsigned v[3] = {weld[t.x], weld[t.y], weld[t.z]};
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
            ++counts.degenerate;
            continue;
        }
        for (int e = 0; e < 3; ++e) {
            const unsigned a = v[e], b = v[(e + 1) % 3];
            ++undirected[{std::min(a, b), std::max(a, b)}];
            ++directed[{a, b}];
        }
    }
    counts.edges = undirected.size();
    for (const auto& [edge, n] : undirected)
        counts.notShared += n != 2 ? 1 : 0;
    for (const auto& [edge, n] : directed)
        counts.notOpposite += n != 1 ? 1 : 0;
    return counts;
}

// Total triangle area and the enclosed volume (divergence theorem; exact for closed meshes).
inline std::pair<double, double> areaAndVolume(const Mesh& mesh) {
    double area = 0, volume = 0;
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
        area += 0.5 * glm::length(glm::cross(b - a, c - a));
        volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return {area, volume};
}

// Keeps the data that reaches it.
template <typename T>
class Capture : public Processor {
public:
    explicit Capture(std::string id) : Processor(std::move(id)), input_("input") {
        addPort(input_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"Capture", "Capture", "Test", "Keeps its input"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override { data = input_.getData(); }
    std::shared_ptr<const T> data;

private:
    Inport<T> input_;
};

}  // namespace strata::test
