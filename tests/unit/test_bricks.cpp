// The pieces of data-parallel rendering that need no MPI (algorithm/bricks.h): the k-d split
// into bricks, their visibility order from a camera, the pixel ranges and groups of radix-k,
// active-pixel compression, and compositing in order against a double-precision reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "algorithm/bricks.h"
#include "core/error.h"

using namespace strata;

namespace {

Bounds box(glm::dvec3 lo, glm::dvec3 hi) {
    Bounds b;
    b.min = lo;
    b.max = hi;
    return b;
}

bool inside(const Bounds& b, glm::dvec3 p) {
    return glm::all(glm::greaterThanEqual(p, b.min)) && glm::all(glm::lessThan(p, b.max));
}

// Where the ray o + t d enters the box (t >= 0), or +infinity when it misses it.
double entry(const Bounds& b, glm::dvec3 o, glm::dvec3 d) {
    double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < b.min[a] || o[a] >= b.max[a])
                return std::numeric_limits<double>::infinity();
            continue;
        }
        double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return t0 < t1 ? t0 : std::numeric_limits<double>::infinity();
}

std::vector<WorkPoint> uniformPoints(int n, const Bounds& b, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<WorkPoint> points;
    for (int i = 0; i < n; ++i) {
        const glm::dvec3 p = b.min + glm::dvec3(u(rng), u(rng), u(rng)) * (b.max - b.min);
        points.push_back({p, i % 2 ? 10.0 : 0.0, i % 2 ? 0.0 : 1.0});
    }
    return points;
}

}  // namespace

struct SplitCase {
    int ranks;
};

class BrickSplit : public ::testing::TestWithParam<SplitCase> {};

TEST_P(BrickSplit, BricksAreDisjointCoverTheSceneAndBalanceTheWork) {
    const int ranks = GetParam().ranks;
    const Bounds scene = box({-1.0, 0.0, 2.0}, {3.0, 1.0, 4.0});
    const auto points = uniformPoints(4000, scene, 7);
    const BrickTree tree = splitBricks(scene, points, ranks);
    ASSERT_EQ(tree.ranks(), ranks);
    // Every point (and every split plane's points) in exactly one brick.
    std::vector<double> voxels(std::size_t(ranks), 0.0), triangles(std::size_t(ranks), 0.0);
    double allVoxels = 0.0, allTriangles = 0.0;
    for (const WorkPoint& p : points) {
        int count = 0;
        for (int r = 0; r < ranks; ++r) {
            if (inside(tree.brick(r), p.position)) {
                ++count;
                voxels[std::size_t(r)] += p.voxels;
                triangles[std::size_t(r)] += p.triangles;
            }
        }
        ASSERT_EQ(count, 1) << "point " << p.position.x << " " << p.position.y;
        allVoxels += p.voxels;
        allTriangles += p.triangles;
    }
    for (const auto& node : tree.nodes) {
        if (node.axis < 0)
            continue;
        glm::dvec3 onPlane = scene.center();
        onPlane[node.axis] = node.plane;
        int count = 0;
        for (int r = 0; r < ranks; ++r)
            count += inside(tree.brick(r), onPlane) ? 1 : 0;
        EXPECT_EQ(count, 1) << "a point on the plane " << node.plane << " of axis " << node.axis;
    }
    // Balance: each brick holds 1/ranks of the combined work (voxels and triangles half each),
    // up to a few points either side of each of the (at most 2) planes that bound it per level.
    for (int r = 0; r < ranks; ++r) {
        const double share = 0.5 * voxels[std::size_t(r)] / allVoxels +
                             0.5 * triangles[std::size_t(r)] / allTriangles;
        EXPECT_NEAR(share, 1.0 / ranks, 0.01) << "rank " << r;
    }
}

INSTANTIATE_TEST_SUITE_P(Ranks, BrickSplit,
                         ::testing::Values(SplitCase{1}, SplitCase{2}, SplitCase{3}, SplitCase{4},
                                           SplitCase{5}, SplitCase{8}));

TEST(BrickSplit, EmptyOfPointsCutsByLength) {
    const Bounds scene = box({0.0, 0.0, 0.0}, {4.0, 1.0, 1.0});
    const BrickTree tree = splitBricks(scene, {}, 4);
    for (int r = 0; r < 4; ++r) {
        const Bounds b = tree.brickInScene(r);
        EXPECT_NEAR(b.max.x - b.min.x, 1.0, 1e-9) << "rank " << r;
    }
}

// A point a little outside the scene's box (a fragment interpolated past a silhouette) still
// belongs to exactly one brick: the outer faces are open.
TEST(BrickSplit, PointsOutsideTheSceneBelongToOneBrick) {
    const Bounds scene = box({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0});
    const BrickTree tree = splitBricks(scene, uniformPoints(500, scene, 4), 4);
    for (const glm::dvec3 p : {glm::dvec3(-1e-3, 0.5, 0.5), glm::dvec3(1.0, 1.0, 1.0),
                               glm::dvec3(0.5, 1.001, -0.001), glm::dvec3(-5.0, 7.0, 9.0)}) {
        int count = 0;
        for (int r = 0; r < 4; ++r)
            count += inside(tree.brick(r), p) ? 1 : 0;
        EXPECT_EQ(count, 1) << p.x << " " << p.y << " " << p.z;
    }
}

TEST(BrickSplit, RefusesAnEmptyScene) {
    try {
        splitBricks(Bounds{}, {}, 2);
        FAIL() << "no error";
    } catch (const std::exception& e) {
        EXPECT_STREQ(e.what(),
                     "--distribute data: the scene has no bounds (no mesh or volume with data)");
    }
}

// For many rays from each camera, the bricks a ray meets must come in the visibility order:
// that is what makes front-to-back "over" of the bricks' images exact.
TEST(VisibilityOrder, EveryRayMeetsTheBricksInOrder) {
    const Bounds scene = box({0.0, 0.0, 0.0}, {2.0, 1.0, 1.5});
    const BrickTree tree = splitBricks(scene, uniformPoints(3000, scene, 3), 7);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<Camera> cameras;
    for (const glm::dvec3 eye : {glm::dvec3(5.0, 0.5, 0.7), glm::dvec3(-3.0, 4.0, -2.0),
                                 glm::dvec3(1.0, 0.5, 0.75),    // inside the data
                                 glm::dvec3(0.3, 0.2, 1.4)}) {  // inside, near a corner
        Camera c;
        c.from = eye;
        c.to = scene.center();
        if (glm::length(c.to - c.from) < 1e-9)
            c.to = eye + glm::dvec3(1.0, 0.0, 0.0);
        cameras.push_back(c);
    }
    Camera ortho;
    ortho.projection = Camera::Projection::Orthographic;
    ortho.from = {-4.0, -3.0, 5.0};
    ortho.to = scene.center();
    cameras.push_back(ortho);
    // Edge-on: along the z axis, so every plane of x or y contains the view direction.
    Camera edgeOn = ortho;
    edgeOn.from = {1.0, 0.5, 10.0};
    edgeOn.to = {1.0, 0.5, 0.0};
    edgeOn.up = {0.0, 1.0, 0.0};
    cameras.push_back(edgeOn);
    for (std::size_t c = 0; c < cameras.size(); ++c) {
        const Camera& camera = cameras[c];
        const std::vector<int> order = tree.visibilityOrder(camera);
        ASSERT_EQ(order.size(), 7u);
        std::vector<int> position(7);
        for (int i = 0; i < 7; ++i)
            position[std::size_t(order[std::size_t(i)])] = i;
        const bool orthographic = camera.projection == Camera::Projection::Orthographic;
        const glm::dvec3 view = glm::normalize(camera.to - camera.from);
        for (int k = 0; k < 2000; ++k) {
            glm::dvec3 o = camera.from, d;
            if (orthographic) {
                // Parallel rays from a plane behind the scene.
                o = camera.from + glm::dvec3(u(rng), u(rng), u(rng)) * 3.0;
                d = view;
            } else {
                d = glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
            }
            std::vector<std::pair<double, int>> met;
            for (int r = 0; r < 7; ++r) {
                const double t = entry(tree.brick(r), o, d);
                if (std::isfinite(t))
                    met.push_back({t, r});
            }
            std::sort(met.begin(), met.end());
            for (std::size_t i = 1; i < met.size(); ++i) {
                ASSERT_LT(position[std::size_t(met[i - 1].second)],
                          position[std::size_t(met[i].second)])
                    << "camera " << c << ", ray " << k << ": brick " << met[i - 1].second
                    << " is met first but comes later in the order";
            }
        }
    }
}

TEST(PixelRanges, PartitionTheImage) {
    for (const int ranks : {1, 2, 3, 4, 6, 7, 8, 12, 16, 24}) {
        for (const std::size_t pixels : {std::size_t(1), std::size_t(17), std::size_t(19200)}) {
            std::vector<int> owner(pixels, 0);
            for (int r = 0; r < ranks; ++r) {
                const PixelRange p = radixKRange(r, ranks, pixels);
                ASSERT_LE(p.first + p.count, pixels);
                for (std::size_t i = p.first; i < p.first + p.count; ++i)
                    ++owner[i];
            }
            for (std::size_t i = 0; i < pixels; ++i)
                ASSERT_EQ(owner[i], 1) << ranks << " ranks, " << pixels << " pixels, pixel " << i;
        }
    }
}

// Random premultiplied layers composited in order (float) against the same in double.
TEST(CompositeInOrder, MatchesADoublePrecisionReference) {
    const int ranks = 6;
    const std::size_t pixels = 500;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<std::vector<float>> images(ranks, std::vector<float>(pixels * kPixelFloats));
    for (auto& image : images) {
        for (std::size_t p = 0; p < pixels; ++p) {
            const double a = u(rng) < 0.2 ? 0.0 : u(rng);
            for (int c = 0; c < 3; ++c)
                image[p * kPixelFloats + std::size_t(c)] = float(a * u(rng));
            image[p * kPixelFloats + 3] = float(a);
            image[p * kPixelFloats + 4] =
                a > 0.5 ? float(1.0 + 10.0 * u(rng)) : std::numeric_limits<float>::infinity();
        }
    }
    const std::vector<int> order = {3, 0, 5, 1, 4, 2};
    const std::vector<float> sum = compositeInOrder(images, order);
    for (std::size_t p = 0; p < pixels; ++p) {
        double ref[4] = {0, 0, 0, 0};
        double depth = std::numeric_limits<double>::infinity();
        for (int r : order) {
            const float* f = &images[std::size_t(r)][p * kPixelFloats];
            const double t = 1.0 - ref[3];
            for (int c = 0; c < 4; ++c)
                ref[c] += t * double(f[c]);
            if (!std::isfinite(depth) && std::isfinite(f[4]))
                depth = f[4];
        }
        for (int c = 0; c < 4; ++c) {
            // Six float blends of values in [0, 1]: a few ulps of 1.
            ASSERT_NEAR(sum[p * kPixelFloats + std::size_t(c)], ref[c], 2e-6)
                << "pixel " << p << " channel " << c;
        }
        // The depth is the first layer's, front to back, that has one.
        ASSERT_EQ(double(sum[p * kPixelFloats + 4]), depth) << "pixel " << p;
    }
}

TEST(RadixK, FactorsAndNames) {
    EXPECT_EQ(radixFactors(1), std::vector<int>{});
    EXPECT_EQ(radixFactors(8), (std::vector<int>{2, 2, 2}));
    EXPECT_EQ(radixFactors(12), (std::vector<int>{3, 2, 2}));
    EXPECT_EQ(radixFactors(7), std::vector<int>{7});
    EXPECT_EQ(radixKName(16), "binary swap");
    EXPECT_EQ(radixKName(5), "direct send");
    EXPECT_EQ(radixKName(6), "radix-k 3x2");
}

// Radix-k with compressed pieces, simulated without MPI rank by rank, gives bit for bit the
// image of compositing in the tree's visibility order, for rank counts with and without an odd
// part; the images are mostly empty (each rank's layer covers a stripe), as bricks' are.
TEST(RadixK, CompressedRoundsMatchCompositingInVisibilityOrder) {
    const float inf = std::numeric_limits<float>::infinity();
    for (const int ranks : {2, 3, 4, 5, 6, 8, 12, 16}) {
        const std::size_t pixels = 301;
        const Bounds scene = box({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0});
        const BrickTree tree = splitBricks(scene, uniformPoints(2000, scene, 9), ranks);
        Camera camera;
        camera.from = {0.3, 2.0, 0.8};
        camera.to = {0.5, 0.5, 0.5};
        std::mt19937 rng(static_cast<unsigned>(ranks));
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::vector<std::vector<float>> images(ranks, std::vector<float>(pixels * kPixelFloats));
        for (int r = 0; r < ranks; ++r) {
            auto& image = images[std::size_t(r)];
            for (std::size_t p = 0; p < pixels; ++p) {
                const bool covered = (p * std::size_t(ranks)) / pixels == std::size_t(r) ||
                                     (p % 37 == std::size_t(r) % 37);
                const float a = covered ? float(u(rng)) : 0.0f;
                for (int c = 0; c < 3; ++c)
                    image[p * kPixelFloats + std::size_t(c)] = a * float(u(rng));
                image[p * kPixelFloats + 3] = a;
                image[p * kPixelFloats + 4] = covered && a > 0.3f ? float(u(rng)) : inf;
            }
        }
        const std::vector<float> expected = compositeInOrder(images, tree.visibilityOrder(camera));
        std::vector<std::vector<float>> held = images;
        std::vector<PixelRange> range(std::size_t(ranks), PixelRange{0, pixels});
        std::uint64_t sent = 0, raw = 0;
        for (std::size_t round = 0; round < radixFactors(ranks).size(); ++round) {
            const std::vector<std::vector<float>> before = held;
            const std::vector<PixelRange> rangeBefore = range;
            for (int r = 0; r < ranks; ++r) {
                const RadixGroup g = radixGroup(tree, camera, r, int(round));
                const int k = int(g.members.size());
                const PixelRange h = rangeBefore[std::size_t(r)];
                const PixelRange part = directSendRange(g.position, k, h.count);
                std::vector<std::vector<std::uint8_t>> pieces(static_cast<std::size_t>(k));
                for (int j = 0; j < k; ++j) {
                    const int m = g.members[std::size_t(j)];
                    ASSERT_EQ(rangeBefore[std::size_t(m)].first, h.first) << "member " << m;
                    if (j == g.position)
                        continue;
                    pieces[std::size_t(j)] = compressPixels(
                        before[std::size_t(m)].data() + (h.first + part.first) * kPixelFloats,
                        part.count);
                    sent += pieces[std::size_t(j)].size();
                    raw += part.count * kPixelFloats * sizeof(float);
                }
                range[std::size_t(r)] = {h.first + part.first, part.count};
                compositeRound(
                    g, pieces,
                    held[std::size_t(r)].data() + range[std::size_t(r)].first * kPixelFloats,
                    part.count);
            }
        }
        std::vector<float> assembled(pixels * kPixelFloats, -1.0f);
        for (int r = 0; r < ranks; ++r) {
            const PixelRange p = range[std::size_t(r)];
            ASSERT_EQ(p.first, radixKRange(r, ranks, pixels).first) << ranks << " ranks, " << r;
            ASSERT_EQ(p.count, radixKRange(r, ranks, pixels).count) << ranks << " ranks, " << r;
            std::copy(
                held[std::size_t(r)].begin() + std::ptrdiff_t(p.first * kPixelFloats),
                held[std::size_t(r)].begin() + std::ptrdiff_t((p.first + p.count) * kPixelFloats),
                assembled.begin() + std::ptrdiff_t(p.first * kPixelFloats));
        }
        for (std::size_t i = 0; i < expected.size(); ++i)
            ASSERT_EQ(assembled[i], expected[i]) << ranks << " ranks, float " << i;
        // Mostly empty layers: the pieces travel in well under half their bytes.
        EXPECT_LT(double(sent), 0.5 * double(raw)) << ranks << " ranks";
    }
}

TEST(ActivePixels, CompressionKeepsEveryPixelAndDropsEmptyRuns) {
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> pixels(100 * kPixelFloats, 0.0f);
    for (std::size_t p = 0; p < 100; ++p)
        pixels[p * kPixelFloats + 4] = inf;
    // Active: a run at 10..19, one pixel at 50 with colour but no depth, one at 99 with a
    // depth but no colour (both are not empty: "over" does not pass them through).
    for (std::size_t p = 10; p < 20; ++p) {
        pixels[p * kPixelFloats + 0] = 0.25f;
        pixels[p * kPixelFloats + 3] = 0.5f;
        pixels[p * kPixelFloats + 4] = 3.0f;
    }
    pixels[50 * kPixelFloats + 1] = 0.1f;
    pixels[99 * kPixelFloats + 4] = 7.0f;
    const std::vector<std::uint8_t> bytes = compressPixels(pixels.data(), 100);
    EXPECT_EQ(bytes.size(), 16u + 3u * 8u + 12u * kPixelFloats * sizeof(float));
    std::vector<float> back(100 * kPixelFloats, -1.0f);
    decompressPixels(bytes.data(), bytes.size(), back.data(), 100);
    for (std::size_t i = 0; i < pixels.size(); ++i)
        ASSERT_EQ(back[i], pixels[i]) << "float " << i;
    // All empty: the header and one run.
    std::vector<float> none(7 * kPixelFloats, 0.0f);
    for (std::size_t p = 0; p < 7; ++p)
        none[p * kPixelFloats + 4] = inf;
    EXPECT_EQ(compressPixels(none.data(), 7).size(), 16u + 8u);
    EXPECT_EQ(compressPixels(none.data(), 0).size(), 16u);
}

TEST(ActivePixels, MalformedPiecesAreRefused) {
    std::vector<float> pixels(10 * kPixelFloats, 0.5f);
    std::vector<std::uint8_t> bytes = compressPixels(pixels.data(), 10);
    std::vector<float> out(10 * kPixelFloats);
    EXPECT_THROW(decompressPixels(bytes.data(), bytes.size(), out.data(), 9), Error);
    EXPECT_THROW(decompressPixels(bytes.data(), bytes.size() - 4, out.data(), 10), Error);
    EXPECT_THROW(decompressPixels(bytes.data(), 8, out.data(), 10), Error);
    bytes[16] = 3;  // the first empty run grows past the pixels
    EXPECT_THROW(compositeCompressed(bytes.data(), bytes.size(), out.data(), 10, true), Error);
}

namespace {

// One sub-sample: premultiplied RGBA and depth.
void put(std::vector<float>& image, std::size_t index, glm::vec4 c, float depth) {
    for (int k = 0; k < 4; ++k)
        image[index * kPixelFloats + std::size_t(k)] = c[k];
    image[index * kPixelFloats + 4] = depth;
}

}  // namespace

// The box filter of a supersampled composite (downsample.comp's, on the CPU): each pixel the
// mean of its own n x n sub-samples' premultiplied colours and the nearest of their depths.
TEST(DownsampleSubsamples, MeanColourNearestDepthOfEachPixelsOwnSubsamples) {
    const float inf = std::numeric_limits<float>::infinity();
    for (int n : {1, 2, 3, 4}) {
        const int width = 3, height = 2, fine = width * n;
        std::vector<float> samples(std::size_t(fine) * std::size_t(height * n) * kPixelFloats);
        std::mt19937 random(7u + unsigned(n));
        std::uniform_real_distribution<float> u(0.0f, 1.0f);
        std::vector<glm::dvec4> sums(std::size_t(width * height), glm::dvec4(0.0));
        std::vector<float> nearest(std::size_t(width * height), inf);
        for (int y = 0; y < height * n; ++y) {
            for (int x = 0; x < fine; ++x) {
                const float a = u(random);
                const glm::vec4 c(u(random) * a, u(random) * a, u(random) * a, a);
                // Some sub-samples met nothing.
                const float depth = u(random) < 0.3f ? inf : 10.0f + 100.0f * u(random);
                put(samples, std::size_t(y) * std::size_t(fine) + std::size_t(x), c, depth);
                const std::size_t pixel =
                    std::size_t(y / n) * std::size_t(width) + std::size_t(x / n);
                sums[pixel] += glm::dvec4(c);
                nearest[pixel] = std::min(nearest[pixel], depth);
            }
        }
        const std::vector<float> out = downsampleSubsamples(samples, width, height, n);
        ASSERT_EQ(out.size(), std::size_t(width * height) * kPixelFloats);
        for (std::size_t p = 0; p < std::size_t(width * height); ++p) {
            for (int k = 0; k < 4; ++k)
                EXPECT_NEAR(out[p * kPixelFloats + std::size_t(k)], sums[p][k] / double(n * n),
                            1e-6)
                    << "n " << n << " pixel " << p << " channel " << k;
            EXPECT_EQ(out[p * kPixelFloats + 4], nearest[p]) << "n " << n << " pixel " << p;
        }
        if (n == 1) {
            EXPECT_EQ(out, samples);
        }
    }
}

TEST(DownsampleSubsamples, AnInteriorPixelKeepsItsColourAndAnEmptyOneStaysEmpty) {
    const float inf = std::numeric_limits<float>::infinity();
    std::vector<float> samples(std::size_t(4 * 2) * kPixelFloats);  // 2x1 pixels of 2x2
    const glm::vec4 surface(0.3f, 0.2f, 0.1f, 0.5f);
    for (int y = 0; y < 2; ++y) {
        put(samples, std::size_t(y) * 4 + 0, surface, 5.0f + float(y));
        put(samples, std::size_t(y) * 4 + 1, surface, 7.0f);
        put(samples, std::size_t(y) * 4 + 2, glm::vec4(0.0f), inf);
        put(samples, std::size_t(y) * 4 + 3, glm::vec4(0.0f), inf);
    }
    const std::vector<float> out = downsampleSubsamples(samples, 2, 1, 2);
    for (int k = 0; k < 4; ++k) {
        EXPECT_FLOAT_EQ(out[std::size_t(k)], surface[k]);
        EXPECT_EQ(out[kPixelFloats + std::size_t(k)], 0.0f);
    }
    EXPECT_EQ(out[4], 5.0f);
    EXPECT_EQ(out[kPixelFloats + 4], inf);
    EXPECT_THROW(downsampleSubsamples(samples, 2, 2, 2), Error);
}

// Load balance: a styled volume's blocks weigh by their visible voxels (kEmptyBlockWork for
// empty ones), so the split of a volume that is visible in its lower half only moves into it;
// without a style every voxel counts alike and the cut is in the middle.
TEST(BrickSplit, VisibleVoxelsWeighMoreThanEmptyOnes) {
    auto volume = std::make_shared<Volume>();
    volume->dimensions = {32, 8, 8};
    volume->format = VoxelFormat::Float32;
    volume->bytes.resize(volume->voxelCount() * sizeof(float));
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 32; ++x) {
                const float v = x < 16 ? 1.0f : 0.0f;
                std::memcpy(volume->bytes.data() + ((z * 8 + y) * 32 + x) * sizeof(float), &v,
                            sizeof(float));
            }
    const Bounds scene = volume->worldBounds();
    const BrickTree plain = splitBricks(scene, workPoints({}, {volume}), 2);
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction.points = {{0.0, {1.0, 1.0, 1.0, 0.0}}, {1.0, {1.0, 1.0, 1.0, 1.0}}};
    volume->style = style;
    const BrickTree weighed = splitBricks(scene, workPoints({}, {volume}), 2);
    ASSERT_EQ(plain.nodes[0].axis, 0);
    ASSERT_EQ(weighed.nodes[0].axis, 0);
    EXPECT_NEAR(plain.nodes[0].plane, 15.5, 0.6);
    // Visible: 16 voxel columns of weight 1; empty: 16 of kEmptyBlockWork. Half the work lies
    // below x = 16 (1 + kEmptyBlockWork) / 2 - 0.5 = 9.5.
    EXPECT_NEAR(weighed.nodes[0].plane, 16.0 * (1.0 + kEmptyBlockWork) / 2.0 - 0.5, 0.6);
}
