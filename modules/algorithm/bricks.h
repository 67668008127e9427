#pragma once

// The algorithms of data-parallel rendering that need no MPI (`strata run --distribute data`,
// apps/distribute.h): the scene's bounds split into one convex brick per rank by a k-d tree
// balanced by voxels and triangles, the bricks' visibility order from a camera, compositing
// premultiplied images in that order, the pixel ranges each compositing scheme leaves a rank,
// and the CPU copy of the supersampled capture's box filter.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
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
// grid of at most `volumeSamples` per axis, each standing for the voxels around it). A volume
// with a style and its voxels weighs each block by what its rays cost: its voxels times
// kEmptyBlockWork + (1 - kEmptyBlockWork) f, f the fraction of 64 voxels spread over the block
// that the transfer function makes visible (opacity above 0), so that bricks of empty space,
// which empty-space skipping crosses cheaply, count for less. Without its voxels (a grid read
// from a header) every voxel counts alike.
constexpr double kEmptyBlockWork = 0.25;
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

// Radix-k compositing (Peterka et al. 2009) in the rounds the k-d tree's shape allows: the
// factors of the rank count are its odd part m (left out when 1) and then a 2 for every factor
// 2, so 12 ranks composite in rounds of 3, 2 and 2. In round i with factor k and stride s (the
// product of the factors before it) a rank exchanges with the k ranks base + j s (j < k), the
// leaves of the k-d node holding ranks [s k floor(r / (s k)), + s k): with the tree's split at
// floor(n / 2) every such block is one subtree (tested), so the k pieces composite in the
// tree's visibility order. Each member keeps the j-th of k parts of what it held. One factor
// of 2 per round is binary swap; the odd part alone is direct send.
std::vector<int> radixFactors(int ranks);
// What rank `rank` holds after every round of radix-k on `ranks` ranks.
PixelRange radixKRange(int rank, int ranks, std::size_t pixels);
// "binary swap", "direct send" or "radix-k 3x2x2": what compositing on `ranks` ranks does.
std::string radixKName(int ranks);

// A rank's group in round `round` of radix-k: the ranks it exchanges with (rank order; a
// member's position is its index, and it keeps the position-th part of what it held) and,
// front to back for the camera, their positions (the tree's visibility order within the
// node). Throws Error when the tree has no node for the group (a tree of another rank count).
struct RadixGroup {
    std::vector<int> members;
    int position = 0;
    std::vector<int> frontToBack;
};
RadixGroup radixGroup(const BrickTree& tree, const Camera& camera, int rank, int round);

// Active-pixel compression of a run of pixels (kPixelFloats each), as IceT compresses: a run of
// empty pixels (premultiplied RGBA all zero, no depth) is the identity of "over" on either side,
// so it travels as its length, and only the other pixels' floats are sent. The bytes are
//   u64 pixel count, u64 run count R, R pairs of u32 (empty run, active run), the active
//   pixels' floats
// (host byte order: the ranks of one job share it). Compositing the compressed pixels with the
// receiver's skips the empty runs, so the result is bit for bit the uncompressed one.
std::vector<std::uint8_t> compressPixels(const float* pixels, std::size_t count);
// Composites compressed pixels with `mine` (count pixels) in place, the compressed ones in
// front or behind. Throws Error when `data` is not the compression of `count` pixels.
void compositeCompressed(const std::uint8_t* data, std::size_t bytes, float* mine,
                         std::size_t count, bool compressedInFront);
// Writes the compressed pixels into `out` (count pixels; empty runs become zeros and
// +infinity). Throws Error as compositeCompressed does.
void decompressPixels(const std::uint8_t* data, std::size_t bytes, float* out, std::size_t count);

// The end of one round on one rank: `mine` (count pixels) is its own piece of its part, and
// `pieces[j]` the compressed piece member j sent (ignored at the rank's own position); the
// pieces are composited front to back in `group.frontToBack` into `mine`. Bit for bit what
// compositeInOrder makes of the same pieces uncompressed.
void compositeRound(const RadixGroup& group, const std::vector<std::vector<std::uint8_t>>& pieces,
                    float* mine, std::size_t count);

// Composites every rank's image (kPixelFloats a pixel, all of the same size) in the bricks'
// visibility order on one process: the reference the distributed compositing must match.
std::vector<float> compositeInOrder(const std::vector<std::vector<float>>& images,
                                    const std::vector<int>& order);

}  // namespace strata
