#pragma once

// The algorithms of data-parallel rendering that need no MPI (`strata run --distribute data`,
// apps/distribute.h): the scene's bounds split into one convex brick per rank by a k-d tree
// balanced by voxels and triangles, the bricks' visibility order from a camera, compositing
// premultiplied images in that order, the pixel ranges each compositing scheme leaves a rank,
// and the CPU copy of the supersampled capture's box filter.

#include <cstddef>
#include <memory>
#include <vector>

#include "data/camera.h"
#include "data/mesh.h"
#include "data/volume.h"

namespace strata {

// A point that stands for work: a triangle's centroid (triangles 1) or a block of voxels
// (voxels: how many it stands for).
struct WorkPoint {
    glm::dvec3 position{0.0};
    double voxels = 0.0;
    double triangles = 0.0;
};

// The work points of meshes (every triangle's centroid) and volumes (their voxel centres on a
// grid of at most `volumeSamples` per axis, each standing for the voxels around it).
std::vector<WorkPoint> workPoints(const std::vector<std::shared_ptr<const Mesh>>& meshes,
                                  const std::vector<std::shared_ptr<const Volume>>& volumes,
                                  int volumeSamples = 32);

// A k-d tree of bricks, one leaf per rank. Node 0 is the root; a node with ranks [first,
// first + count) splits at `plane` on `axis` into `low` (the first count / 2 ranks, below the
// plane) and `high` (the rest, at or above it); a leaf has axis -1. Bricks are half-open
// (min <= p < max), so a point on a split plane belongs to the high side only.
struct BrickTree {
    struct Node {
        int axis = -1;
        double plane = 0.0;
        int low = -1, high = -1;
        int firstRank = 0, ranks = 1;
        Bounds box;
    };
    std::vector<Node> nodes;
    Bounds scene;  // the box that was split

    int ranks() const { return nodes.empty() ? 0 : nodes[0].ranks; }
    const Node& leaf(int rank) const;
    Bounds brick(int rank) const { return leaf(rank).box; }
    // The brick within the scene's box (the outer faces of the bricks are open, at
    // kOpenFace): for statistics.
    Bounds brickInScene(int rank) const;
    // The node holding exactly ranks [first, first + count); -1 when there is none.
    int node(int first, int count) const;
    // Whether the low child of `node` is in front of the high one for this camera: the side
    // holding the eye (perspective), the side the view direction comes from (orthographic).
    // For a camera inside the data this still holds: every ray starts on the eye's side and
    // crosses the plane at most once.
    bool lowInFront(int node, const Camera& camera) const;
    // Every rank, front to back for this camera.
    std::vector<int> visibilityOrder(const Camera& camera) const;
};

// Splits `scene` into `ranks` bricks. Each node splits its brick across its longest side (of
// the brick clipped to the scene) where the weight below the plane is count/2 of the node's
// ranks over count of its weight, with voxels and triangles each counting half (their shares
// of the node's totals; only one of them when the other is absent). Without work points in a
// node the brick is cut at that fraction of its length (within the scene). The root's faces
// are open (at -kOpenFace and kOpenFace), so that every point belongs to exactly one brick,
// also one a little outside the scene's box.
constexpr double kOpenFace = 1e30;
BrickTree splitBricks(const Bounds& scene, const std::vector<WorkPoint>& points, int ranks);

// Five floats a pixel: premultiplied RGBA and the depth (+infinity: none).
constexpr int kPixelFloats = 5;

// front over back, `pixels` pixels, into out (which may be either input): colour
// front + (1 - front alpha) back; depth the front's where it is finite, else the back's.
void compositeOver(const float* front, const float* back, float* out, std::size_t pixels);

// The box filter of glsl/abuffer/downsample.comp, on the CPU: `samples` is an image of
// (width * samplesPerAxis) x (height * samplesPerAxis) sub-samples, kPixelFloats each, rows
// from the top; the result is width x height pixels, each the mean of its sub-samples'
// premultiplied colours and the nearest of their depths. For --distribute data, whose bricks
// are composited per sub-sample and filtered after compositing, so that the image is what one
// process's GPU pass makes (the same sums in the same order: see the definition).
std::vector<float> downsampleSubsamples(const std::vector<float>& samples, int width, int height,
                                        int samplesPerAxis);

// The pixels [first, first + count) a rank ends up owning.
struct PixelRange {
    std::size_t first = 0;
    std::size_t count = 0;
};
// Direct send: rank r owns the r-th of `ranks` nearly equal parts of the image.
PixelRange directSendRange(int rank, int ranks, std::size_t pixels);
// Binary swap on 2^k ranks: in round j the range held is halved and the rank whose bit j is 0
// keeps the first half; this is what is left after the last round.
PixelRange binarySwapRange(int rank, int ranks, std::size_t pixels);
bool isPowerOfTwo(int n);

// Composites every rank's image (kPixelFloats a pixel, all of the same size) in the bricks'
// visibility order on one process: the reference the distributed compositing must match.
std::vector<float> compositeInOrder(const std::vector<std::vector<float>>& images,
                                    const std::vector<int>& order);

}  // namespace strata
