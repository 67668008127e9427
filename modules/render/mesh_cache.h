#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "data/mesh.h"
#include "gl/objects.h"
#include "render/abuffer.h"

namespace strata {

// GPU copies of meshes, keyed by geometry rather than by the Mesh object: a restyled copy
// (MeshAppearance makes a new Mesh with another colour or opacity) finds the geometry already
// on the GPU by its content, so an appearance change uploads nothing but, where the vertex
// colours changed, the colours. The material colour and opacity are never baked into a
// buffer; the draw passes them as uniforms.
class MeshCache {
public:
    struct Draw {
        const gl::VertexArray* layout = nullptr;
        GLsizei indexCount = 0;
        bool vertexColors = false;
    };

    // The mesh on the GPU, uploading what is not there yet (validated first: Error "<who>: ...").
    // Allocations are counted in `allocations`.
    Draw get(const std::shared_ptr<const Mesh>& mesh, GpuAllocations& allocations,
             const std::string& who);
    // Forgets every copy that none of `meshes` uses.
    void keepOnly(const std::vector<std::shared_ptr<const Mesh>>& meshes);
    // Geometry and colour uploads since the cache was made (for the statistics and tests).
    int geometryUploads() const { return geometryUploads_; }
    int colorUploads() const { return colorUploads_; }

private:
    struct Geometry {
        std::uint64_t hash = 0;
        std::size_t vertexCount = 0, triangleCount = 0;
        gl::Buffer vertices;  // position, normal
        gl::Buffer indices;
        gl::VertexArray layout;
        std::uint64_t colorsHash = 0;  // what `colors` holds (0: nothing)
        gl::Buffer colors;             // vec4 per vertex, when a mesh has vertex colours
        std::vector<std::weak_ptr<const Mesh>> users;
    };
    Geometry& find(const std::shared_ptr<const Mesh>& mesh, GpuAllocations& allocations,
                   const std::string& who);

    std::vector<std::unique_ptr<Geometry>> geometries_;
    int geometryUploads_ = 0;
    int colorUploads_ = 0;
};

}  // namespace strata
