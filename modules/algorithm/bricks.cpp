#include "bricks.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

#include "core/error.h"

namespace strata {

namespace {

// The scalar the renderer samples at voxel (x, y, z) under `scalar` (the ray caster's choice:
// the value, the magnitude, or one component).
double styledScalar(const Volume& v, VolumeStyle::Scalar scalar, int x, int y, int z) {
    if (scalar == VolumeStyle::Scalar::Magnitude) {
        double sum = 0.0;
        for (int c = 0; c < v.components; ++c)
            sum += v.value(x, y, z, c) * v.value(x, y, z, c);
        return std::sqrt(sum);
    }
    const int pick = scalar == VolumeStyle::Scalar::Y   ? 1
                     : scalar == VolumeStyle::Scalar::Z ? 2
                                                        : 0;
    return v.value(x, y, z, std::min(pick, v.components - 1));
}

// The fraction of up to 4 x 4 x 4 voxels spread over block b (of n blocks per axis) that the
// volume's transfer function gives an opacity above zero.
double visibleFraction(const Volume& v, glm::ivec3 b, glm::ivec3 n) {
    const glm::ivec3 d = v.dimensions;
    int seen = 0, visible = 0;
    for (int k = 0; k < 4; ++k) {
        for (int j = 0; j < 4; ++j) {
            for (int i = 0; i < 4; ++i) {
                const glm::dvec3 f = (glm::dvec3(b) + (glm::dvec3(i, j, k) + 0.5) / 4.0) /
                                     glm::dvec3(n) * glm::dvec3(d);
                const glm::ivec3 p = glm::clamp(glm::ivec3(glm::floor(f)), glm::ivec3(0), d - 1);
                const double s = styledScalar(v, v.style->scalar, p.x, p.y, p.z);
                ++seen;
                if (std::isfinite(s) && v.style->transferFunction.sample(s).a > 0.0)
                    ++visible;
            }
        }
    }
    return double(visible) / double(seen);
}

}  // namespace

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
        const bool weighVisibility = volume->style && volume->expectedBytes() &&
                                     *volume->expectedBytes() == volume->bytes.size();
        for (int k = 0; k < n.z; ++k) {
            for (int j = 0; j < n.y; ++j) {
                for (int i = 0; i < n.x; ++i) {
                    const glm::dvec3 index =
                        (glm::dvec3(i, j, k) + 0.5) / glm::dvec3(n) * glm::dvec3(d) - 0.5;
                    const double weight =
                        weighVisibility
                            ? kEmptyBlockWork + (1.0 - kEmptyBlockWork) *
                                                    visibleFraction(*volume, glm::ivec3(i, j, k), n)
                            : 1.0;
                    points.push_back(
                        {glm::dvec3(m * glm::dvec4(index, 1.0)), perBlock * weight, 0.0});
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

PixelRange directSendRange(int rank, int ranks, std::size_t pixels) {
    const std::size_t first = pixels * std::size_t(rank) / std::size_t(ranks);
    const std::size_t last = pixels * std::size_t(rank + 1) / std::size_t(ranks);
    return {first, last - first};
}

std::vector<int> radixFactors(int ranks) {
    std::vector<int> factors;
    int odd = std::max(ranks, 1), twos = 0;
    while (odd % 2 == 0) {
        odd /= 2;
        ++twos;
    }
    if (odd > 1)
        factors.push_back(odd);
    factors.insert(factors.end(), std::size_t(twos), 2);
    return factors;
}

PixelRange radixKRange(int rank, int ranks, std::size_t pixels) {
    PixelRange held{0, pixels};
    int stride = 1;
    for (const int k : radixFactors(ranks)) {
        const int j = (rank / stride) % k;
        const PixelRange part = directSendRange(j, k, held.count);
        held = {held.first + part.first, part.count};
        stride *= k;
    }
    return held;
}

std::string radixKName(int ranks) {
    const std::vector<int> factors = radixFactors(ranks);
    if (factors.empty())
        return "none";
    if (factors.size() == 1)
        return factors[0] == 2 ? "binary swap" : "direct send";
    if (factors[0] == 2)
        return "binary swap";
    std::string name = "radix-k ";
    for (std::size_t i = 0; i < factors.size(); ++i)
        name += (i ? "x" : "") + std::to_string(factors[i]);
    return name;
}

RadixGroup radixGroup(const BrickTree& tree, const Camera& camera, int rank, int round) {
    const std::vector<int> factors = radixFactors(tree.ranks());
    if (round < 0 || std::size_t(round) >= factors.size())
        throw Error("radix-k: no round " + std::to_string(round) + " on " +
                    std::to_string(tree.ranks()) + " ranks");
    int stride = 1;
    for (int i = 0; i < round; ++i)
        stride *= factors[std::size_t(i)];
    const int k = factors[std::size_t(round)];
    const int block = (rank / (stride * k)) * (stride * k);
    if (tree.node(block, stride * k) < 0)
        throw Error("radix-k: the k-d tree has no node for ranks " + std::to_string(block) +
                    " to " + std::to_string(block + stride * k - 1));
    RadixGroup g;
    const int base = block + rank % stride;
    for (int j = 0; j < k; ++j)
        g.members.push_back(base + j * stride);
    g.position = (rank / stride) % k;
    for (const int r : tree.visibilityOrder(camera)) {
        const auto at = std::find(g.members.begin(), g.members.end(), r);
        if (at != g.members.end())
            g.frontToBack.push_back(int(at - g.members.begin()));
    }
    return g;
}

namespace {

bool emptyPixel(const float* p) {
    return p[0] == 0.0f && p[1] == 0.0f && p[2] == 0.0f && p[3] == 0.0f && !std::isfinite(p[4]);
}

// The runs and the floats of a compressed range, checked against its size.
struct CompressedView {
    std::uint64_t pixels = 0, runs = 0;
    const std::uint8_t* runData = nullptr;
    const std::uint8_t* floats = nullptr;

    CompressedView(const std::uint8_t* data, std::size_t bytes, std::size_t expectedPixels) {
        auto fail = [&](const std::string& what) {
            return Error("data-parallel compositing: a compressed piece " + what + " (a bug)");
        };
        if (bytes < 16)
            throw fail("of " + std::to_string(bytes) + " bytes has no header");
        std::memcpy(&pixels, data, 8);
        std::memcpy(&runs, data + 8, 8);
        if (pixels != expectedPixels)
            throw fail("holds " + std::to_string(pixels) + " pixels, expected " +
                       std::to_string(expectedPixels));
        if (runs > pixels + 1 || 16 + runs * 8 > bytes)
            throw fail("claims " + std::to_string(runs) + " runs in " + std::to_string(bytes) +
                       " bytes");
        runData = data + 16;
        floats = runData + runs * 8;
        std::uint64_t covered = 0, active = 0;
        for (std::uint64_t r = 0; r < runs; ++r) {
            std::uint32_t e = 0, a = 0;
            std::memcpy(&e, runData + r * 8, 4);
            std::memcpy(&a, runData + r * 8 + 4, 4);
            covered += std::uint64_t(e) + a;
            active += a;
        }
        if (covered != pixels ||
            std::size_t(floats - data) + active * kPixelFloats * sizeof(float) != bytes)
            throw fail("does not add up: its runs cover " + std::to_string(covered) + " of " +
                       std::to_string(pixels) + " pixels");
    }

    // f(first, count, floats of those pixels) for every active run.
    template <class F>
    void forEachActive(F&& f) const {
        std::size_t at = 0;
        const std::uint8_t* next = floats;
        std::vector<float> active;  // copied out: the bytes need not be aligned for floats
        for (std::uint64_t r = 0; r < runs; ++r) {
            std::uint32_t e = 0, a = 0;
            std::memcpy(&e, runData + r * 8, 4);
            std::memcpy(&a, runData + r * 8 + 4, 4);
            at += e;
            if (a > 0) {
                active.resize(std::size_t(a) * kPixelFloats);
                std::memcpy(active.data(), next, active.size() * sizeof(float));
                f(at, std::size_t(a), active.data());
                next += active.size() * sizeof(float);
                at += a;
            }
        }
    }
};

}  // namespace

std::vector<std::uint8_t> compressPixels(const float* pixels, std::size_t count) {
    std::vector<std::uint32_t> runs;
    std::size_t active = 0;
    for (std::size_t p = 0; p < count;) {
        std::uint32_t e = 0, a = 0;
        while (p < count && e < UINT32_MAX && emptyPixel(pixels + p * kPixelFloats)) {
            ++e;
            ++p;
        }
        while (p < count && a < UINT32_MAX && !emptyPixel(pixels + p * kPixelFloats)) {
            ++a;
            ++p;
        }
        runs.push_back(e);
        runs.push_back(a);
        active += a;
    }
    const std::uint64_t header[2] = {count, runs.size() / 2};
    std::vector<std::uint8_t> out(16 + runs.size() * 4 + active * kPixelFloats * sizeof(float));
    std::memcpy(out.data(), header, 16);
    std::memcpy(out.data() + 16, runs.data(), runs.size() * 4);
    std::uint8_t* next = out.data() + 16 + runs.size() * 4;
    std::size_t at = 0;
    for (std::size_t r = 0; r < runs.size(); r += 2) {
        at += runs[r];
        const std::size_t bytes = std::size_t(runs[r + 1]) * kPixelFloats * sizeof(float);
        std::memcpy(next, pixels + at * kPixelFloats, bytes);
        next += bytes;
        at += runs[r + 1];
    }
    return out;
}

void compositeCompressed(const std::uint8_t* data, std::size_t bytes, float* mine,
                         std::size_t count, bool compressedInFront) {
    CompressedView(data, bytes, count)
        .forEachActive([&](std::size_t first, std::size_t n, const float* active) {
            float* m = mine + first * kPixelFloats;
            if (compressedInFront)
                compositeOver(active, m, m, n);
            else
                compositeOver(m, active, m, n);
        });
}

void decompressPixels(const std::uint8_t* data, std::size_t bytes, float* out, std::size_t count) {
    const CompressedView view(data, bytes, count);
    for (std::size_t p = 0; p < count; ++p) {
        float* o = out + p * kPixelFloats;
        o[0] = o[1] = o[2] = o[3] = 0.0f;
        o[4] = std::numeric_limits<float>::infinity();
    }
    view.forEachActive([&](std::size_t first, std::size_t n, const float* active) {
        std::memcpy(out + first * kPixelFloats, active, n * kPixelFloats * sizeof(float));
    });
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

void compositeRound(const RadixGroup& group, const std::vector<std::vector<std::uint8_t>>& pieces,
                    float* mine, std::size_t count) {
    std::vector<float> sum(count * kPixelFloats, 0.0f);
    for (std::size_t p = 0; p < count; ++p)
        sum[p * kPixelFloats + 4] = std::numeric_limits<float>::infinity();
    for (const int j : group.frontToBack) {
        if (j == group.position)
            compositeOver(sum.data(), mine, sum.data(), count);
        else
            compositeCompressed(pieces.at(std::size_t(j)).data(), pieces[std::size_t(j)].size(),
                                sum.data(), count, false);
    }
    std::copy(sum.begin(), sum.end(), mine);
}

}  // namespace strata
