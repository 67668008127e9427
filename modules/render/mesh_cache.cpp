#include "render/mesh_cache.h"

#include <algorithm>

#include "core/content_hash.h"

namespace strata {
namespace {

// Interleaved vertex as the mesh shaders read it (glsl/mesh/mesh.vert, locations 0 and 1); the
// colours (location 2) are a buffer of their own, so that restyling touches only them.
struct Vertex {
    glm::vec3 position;
    glm::vec3 normal;
};

std::uint64_t geometryHash(const Mesh& mesh) {
    ContentHash h;
    h.add(static_cast<std::uint64_t>(mesh.positions.size()));
    h.add(mesh.positions.data(), mesh.positions.size() * sizeof(glm::vec3));
    h.add(mesh.normals.data(), mesh.normals.size() * sizeof(glm::vec3));
    h.add(static_cast<std::uint64_t>(mesh.triangles.size()));
    h.add(mesh.triangles.data(), mesh.triangles.size() * sizeof(glm::uvec3));
    return h.value();
}

std::uint64_t colorsHash(const Mesh& mesh) {
    if (mesh.colors.empty())
        return 0;
    ContentHash h;
    h.add(mesh.colors.data(), mesh.colors.size() * sizeof(glm::vec4));
    return h.value() | 1;  // never 0, which means "no colours"
}

bool uses(const std::vector<std::weak_ptr<const Mesh>>& users, const Mesh* mesh) {
    return std::any_of(users.begin(), users.end(),
                       [&](const auto& user) { return user.lock().get() == mesh; });
}

}  // namespace

MeshCache::Geometry& MeshCache::find(const std::shared_ptr<const Mesh>& mesh,
                                     GpuAllocations& allocations, const std::string& who) {
    // The same object as before: nothing to hash.
    for (const auto& g : geometries_) {
        if (uses(g->users, mesh.get()))
            return *g;
    }
    mesh->validate(who);
    const std::uint64_t hash = geometryHash(*mesh);
    for (const auto& g : geometries_) {
        if (g->hash == hash && g->vertexCount == mesh->positions.size() &&
            g->triangleCount == mesh->triangles.size()) {
            g->users.push_back(mesh);
            return *g;
        }
    }
    auto g = std::make_unique<Geometry>();
    g->hash = hash;
    g->vertexCount = mesh->positions.size();
    g->triangleCount = mesh->triangles.size();
    g->users.push_back(mesh);
    std::vector<Vertex> vertices(mesh->positions.size());
    for (std::size_t i = 0; i < vertices.size(); ++i)
        vertices[i] = {mesh->positions[i], mesh->normals[i]};
    if (!vertices.empty())
        g->vertices.allocate(vertices);
    if (!mesh->triangles.empty())
        g->indices.allocate(mesh->triangles.vector());
    allocations.add(g->vertices.size() + g->indices.size());
    if (!mesh->triangles.empty()) {
        g->layout.setVertexBuffer(0, g->vertices, 0, sizeof(Vertex));
        g->layout.setAttribute(0, 0, 3, GL_FLOAT, offsetof(Vertex, position));
        g->layout.setAttribute(1, 0, 3, GL_FLOAT, offsetof(Vertex, normal));
        g->layout.setIndexBuffer(g->indices);
    }
    ++geometryUploads_;
    geometries_.push_back(std::move(g));
    return *geometries_.back();
}

MeshCache::Draw MeshCache::get(const std::shared_ptr<const Mesh>& mesh, GpuAllocations& allocations,
                               const std::string& who) {
    Geometry& g = find(mesh, allocations, who);
    Draw draw;
    draw.layout = &g.layout;
    draw.indexCount = static_cast<GLsizei>(g.triangleCount * 3);
    draw.vertexColors = !mesh->colors.empty();
    if (draw.vertexColors && draw.indexCount > 0) {
        const std::uint64_t hash = colorsHash(*mesh);
        if (hash != g.colorsHash) {
            const std::size_t bytes = mesh->colors.size() * sizeof(glm::vec4);
            if (g.colors.size() != bytes) {
                g.colors.allocate(mesh->colors.vector());
                allocations.add(bytes);
            } else {
                g.colors.upload(mesh->colors.data(), bytes);
            }
            g.colorsHash = hash;
            g.layout.setVertexBuffer(1, g.colors, 0, sizeof(glm::vec4));
            g.layout.setAttribute(2, 1, 4, GL_FLOAT, 0);
            ++colorUploads_;
        }
    }
    return draw;
}

void MeshCache::keepOnly(const std::vector<std::shared_ptr<const Mesh>>& meshes) {
    for (auto& g : geometries_) {
        std::erase_if(g->users, [&](const auto& user) {
            const auto source = user.lock();
            return !source || std::find(meshes.begin(), meshes.end(), source) == meshes.end();
        });
    }
    std::erase_if(geometries_, [](const auto& g) { return g->users.empty(); });
}

}  // namespace strata
