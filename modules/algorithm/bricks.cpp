#include "bricks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace strata {

std::vector<WorkPoint> workPoints(const std::vector<std::shared_ptr<const Mesh>>& meshes,
                                  const std::vector<std::shared_ptr<const Volume>>& volumes,
                                  int volumeSamples) {
    std::vector<WorkPoint> points;
    for (const auto& mesh : meshes) {
        for (const auto& t : mesh->triangles) {
            const glm::dvec3 c =
                (glm::dvec3(mesh->positions[t.x]) + glm::dvec3(mesh->positions[t.y]) +
                 glm::dvec3(mesh->positions[t.z])) /
                3.0;
            points.push_back({c, 0.0, 1.0});
        }
    }
    for (const auto& volume : volumes) {
        const glm::ivec3 d = volume->dimensions;
        if (d.x < 1 || d.y < 1 || d.z < 1)
            continue;
        // Blocks of about d / volumeSamples voxels per axis, each at its centre.
        glm::ivec3 n;
        for (int a = 0; a < 3; ++a)
            n[a] = std::min(d[a], volumeSamples);
        const glm::dmat4 m = volume->indexToWorld();
        const double perBlock = double(volume->voxelCount()) / (double(n.x) * n.y * n.z);
        for (int k = 0; k < n.z; ++k) {
            for (int j = 0; j < n.y; ++j) {
                for (int i = 0; i < n.x; ++i) {
                    const glm::dvec3 index =
                        (glm::dvec3(i, j, k) + 0.5) / glm::dvec3(n) * glm::dvec3(d) - 0.5;
                    points.push_back({glm::dvec3(m * glm::dvec4(index, 1.0)), perBlock, 0.0});
                }
            }
        }
    }
    return points;
}

const BrickTree::Node& BrickTree::leaf(int rank) const {
    int n = 0;
    while (nodes[std::size_t(n)].axis >= 0) {
        const Node& node = nodes[std::size_t(n)];
        const Node& low = nodes[std::size_t(node.low)];
        n = rank < low.firstRank + low.ranks ? node.low : node.high;
    }
    return nodes[std::size_t(n)];
}

int BrickTree::node(int first, int count) const {
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i].firstRank == first && nodes[i].ranks == count)
            return int(i);
    }
    return -1;
}

bool BrickTree::lowInFront(int n, const Camera& camera) const {
    const Node& node = nodes[std::size_t(n)];
    if (camera.projection == Camera::Projection::Orthographic) {
        // Parallel rays: the side they come from is in front; a plane parallel to them is seen
        // edge-on and either order is exact.
        const glm::dvec3 dir = camera.to - camera.from;
        return dir[node.axis] >= 0.0;
    }
    return camera.from[node.axis] < node.plane;
}

std::vector<int> BrickTree::visibilityOrder(const Camera& camera) const {
    std::vector<int> order;
    std::vector<int> stack{0};
    while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        const Node& node = nodes[std::size_t(n)];
        if (node.axis < 0) {
            order.push_back(node.firstRank);
            continue;
        }
        // The front child last on the stack, so it comes out first.
        if (lowInFront(n, camera)) {
            stack.push_back(node.high);
            stack.push_back(node.low);
        } else {
            stack.push_back(node.low);
            stack.push_back(node.high);
        }
    }
    return order;
}

namespace {

void splitNode(BrickTree& tree, int n, const Bounds& scene, std::vector<WorkPoint> points) {
    if (tree.nodes[std::size_t(n)].ranks <= 1)
        return;
    const BrickTree::Node node = tree.nodes[std::size_t(n)];
    // The longest side of the brick within the scene.
    Bounds inside;
    inside.min = glm::max(node.box.min, scene.min);
    inside.max = glm::min(node.box.max, scene.max);
    const glm::dvec3 extent = glm::max(inside.max - inside.min, glm::dvec3(0.0));
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
        if (extent[a] > extent[axis])
            axis = a;
    }
    const int lowRanks = node.ranks / 2;
    const double fraction = double(lowRanks) / double(node.ranks);
    double voxels = 0.0, triangles = 0.0;
    for (const WorkPoint& p : points) {
        voxels += p.voxels;
        triangles += p.triangles;
    }
    // Each kind's share counts half when both are present.
    const double voxelWeight = voxels > 0.0 ? (triangles > 0.0 ? 0.5 : 1.0) / voxels : 0.0;
    const double triangleWeight = triangles > 0.0 ? (voxels > 0.0 ? 0.5 : 1.0) / triangles : 0.0;
    double plane = inside.min[axis] + fraction * extent[axis];
    if (!points.empty()) {
        std::sort(points.begin(), points.end(), [axis](const WorkPoint& a, const WorkPoint& b) {
            return a.position[axis] < b.position[axis];
        });
        double below = 0.0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            below += points[i].voxels * voxelWeight + points[i].triangles * triangleWeight;
            if (below >= fraction - 1e-12) {
                // Between this point and the next, so that both stay on their sides.
                const double here = points[i].position[axis];
                const double next =
                    i + 1 < points.size() ? points[i + 1].position[axis] : inside.max[axis];
                plane = 0.5 * (here + next);
                break;
            }
        }
    }
    // A plane outside the brick's part of the scene would leave a side empty: keep it inside.
    if (!(plane > inside.min[axis] && plane < inside.max[axis]))
        plane = inside.min[axis] + fraction * extent[axis];

    BrickTree::Node low, high;
    low.firstRank = node.firstRank;
    low.ranks = lowRanks;
    low.box = node.box;
    low.box.max[axis] = plane;
    high.firstRank = node.firstRank + lowRanks;
    high.ranks = node.ranks - lowRanks;
    high.box = node.box;
    high.box.min[axis] = plane;
    std::vector<WorkPoint> lowPoints, highPoints;
    for (const WorkPoint& p : points)
        (p.position[axis] < plane ? lowPoints : highPoints).push_back(p);
    tree.nodes[std::size_t(n)].axis = axis;
    tree.nodes[std::size_t(n)].plane = plane;
    tree.nodes[std::size_t(n)].low = int(tree.nodes.size());
    tree.nodes.push_back(low);
    tree.nodes[std::size_t(n)].high = int(tree.nodes.size());
    tree.nodes.push_back(high);
    const int lowIndex = tree.nodes[std::size_t(n)].low;
    const int highIndex = tree.nodes[std::size_t(n)].high;
    splitNode(tree, lowIndex, scene, std::move(lowPoints));
    splitNode(tree, highIndex, scene, std::move(highPoints));
}

}  // namespace

BrickTree splitBricks(const Bounds& scene, const std::vector<WorkPoint>& points, int ranks) {
    if (ranks < 1)
        throw Error("splitBricks: " + std::to_string(ranks) + " ranks, expected 1 or more");
    if (scene.empty())
        throw Error("--distribute data: the scene has no bounds (no mesh or volume with data)");
    BrickTree tree;
    tree.scene = scene;
    BrickTree::Node root;
    root.ranks = ranks;
    // Open outer faces: a fragment at a silhouette may be interpolated a little outside the
    // scene's box (by more than 1e-4 world units, seen on llvmpipe), and must still fall in a
    // brick. Finite, so that the clip box stays a number in JSON and in GLSL.
    root.box.min = glm::dvec3(-kOpenFace);
    root.box.max = glm::dvec3(kOpenFace);
    tree.nodes.push_back(root);
    splitNode(tree, 0, scene, points);
    return tree;
}

Bounds BrickTree::brickInScene(int rank) const {
    Bounds b = brick(rank);
    b.min = glm::max(b.min, scene.min);
    b.max = glm::min(b.max, scene.max);
    return b;
}

void compositeOver(const float* front, const float* back, float* out, std::size_t pixels) {
    for (std::size_t p = 0; p < pixels; ++p) {
        const float* f = front + p * kPixelFloats;
        const float* b = back + p * kPixelFloats;
        float* o = out + p * kPixelFloats;
        const float t = 1.0f - f[3];
        const float depth = std::isfinite(f[4]) ? f[4] : b[4];
        for (int c = 0; c < 4; ++c)
            o[c] = f[c] + t * b[c];
        o[4] = depth;
    }
}

bool isPowerOfTwo(int n) {
    return n > 0 && (n & (n - 1)) == 0;
}

PixelRange directSendRange(int rank, int ranks, std::size_t pixels) {
    const std::size_t first = pixels * std::size_t(rank) / std::size_t(ranks);
    const std::size_t last = pixels * std::size_t(rank + 1) / std::size_t(ranks);
    return {first, last - first};
}

PixelRange binarySwapRange(int rank, int ranks, std::size_t pixels) {
    PixelRange r{0, pixels};
    for (int bit = 1; bit < ranks; bit <<= 1) {
        const std::size_t half = r.count / 2;
        if (rank & bit) {
            r.first += half;
            r.count -= half;
        } else {
            r.count = half;
        }
    }
    return r;
}

// This mirrors glsl/abuffer/downsample.comp operation for operation, so that the data-parallel
// image of a supersampled capture is the one-process image (up to the bricks' ray steps, as
// with samples 1), not a second filter that merely resembles it: the colour is a float sum of
// the sub-samples in the shader's order, then divided by float(n * n); the depth the running
// minimum from +infinity (min(a, b) as GLSL defines it: b < a ? b : a). The shader's rows run
// from the bottom (GL), an Image's from the top, so its j = 0 (the square's bottom row) is
// the last of the square's rows here. Change the two together.
std::vector<float> downsampleSubsamples(const std::vector<float>& samples, int width, int height,
                                        int samplesPerAxis) {
    const int n = samplesPerAxis;
    const std::size_t fine = std::size_t(width) * std::size_t(n);
    if (n < 1 || samples.size() != fine * std::size_t(height) * std::size_t(n) * kPixelFloats)
        throw Error("downsampleSubsamples: " + std::to_string(samples.size() / kPixelFloats) +
                    " sub-samples for " + std::to_string(width) + "x" + std::to_string(height) +
                    " pixels of " + std::to_string(n) + "x" + std::to_string(n));
    std::vector<float> out(std::size_t(width) * std::size_t(height) * kPixelFloats);
    const float count = float(n * n);
    for (int y = 0; y < height; ++y) {
        for (int x = 0; x < width; ++x) {
            float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
            float nearest = std::numeric_limits<float>::infinity();
            for (int j = 0; j < n; ++j) {
                const std::size_t row = std::size_t(y) * std::size_t(n) + std::size_t(n - 1 - j);
                for (int i = 0; i < n; ++i) {
                    const float* s =
                        samples.data() +
                        (row * fine + std::size_t(x) * std::size_t(n) + std::size_t(i)) *
                            kPixelFloats;
                    for (int c = 0; c < 4; ++c)
                        sum[c] += s[c];
                    nearest = s[4] < nearest ? s[4] : nearest;
                }
            }
            float* o =
                out.data() + (std::size_t(y) * std::size_t(width) + std::size_t(x)) * kPixelFloats;
            for (int c = 0; c < 4; ++c)
                o[c] = sum[c] / count;
            o[4] = nearest;
        }
    }
    return out;
}

std::vector<float> compositeInOrder(const std::vector<std::vector<float>>& images,
                                    const std::vector<int>& order) {
    std::vector<float> sum = images.at(std::size_t(order.at(0)));
    const std::size_t pixels = sum.size() / kPixelFloats;
    for (std::size_t i = 1; i < order.size(); ++i)
        compositeOver(sum.data(), images.at(std::size_t(order[i])).data(), sum.data(), pixels);
    return sum;
}

}  // namespace strata
