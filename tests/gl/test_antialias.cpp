// Anti-aliasing by supersampling (the collector's samples) on analytic scenes seen by an
// orthographic camera along -z, 4 world units high, 32 x 32 pixels (a pixel is 0.125 wide):
//  - an opaque triangle whose one visible edge is slanted, against the analytic box-filtered
//    coverage of every pixel (the area of the pixel on the triangle's side of the line);
//  - overlapping transparent quads with axis-parallel edges at samples > 1, against the CPU
//    reference compositor evaluated at every sub-sample's centre and averaged: the exact
//    answer for supersampling, so the sort, the compositing and the box filter are all checked
//    to float rounding.

#include <gtest/gtest.h>

#include <cmath>

#include "algorithm/reference_compositor.h"
#include "core/error.h"
#include "glsl/mesh/shading_constants.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "render_fixture.h"

namespace strata {
namespace {

using test::ImageCapture;
using test::MeshInput;

constexpr int kPixels = 32;
constexpr double kHeight = 4.0;
constexpr double kPixelWidth = kHeight / kPixels;
constexpr double kEyeZ = 10.0;

// The world position (x, y) of a point of pixel (column, row) at fractions (fx, fy) across it;
// row 0 is the image's top.
glm::dvec2 worldOf(int column, int row, double fx, double fy) {
    return {-kHeight / 2 + (column + fx) * kPixelWidth, kHeight / 2 - (row + fy) * kPixelWidth};
}

// The shaded colour of a surface facing the eye; opaque surfaces keep it in float, fragments
// store it clamped in 8 bits.
glm::dvec3 facingColor(glm::dvec3 c) {
    return c * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE) +
           glm::dvec3(STRATA_SHADING_SPECULAR);
}

Camera orthographicCamera() {
    Camera camera;
    camera.projection = Camera::Projection::Orthographic;
    camera.from = {0.0, 0.0, kEyeZ};
    camera.to = {0.0, 0.0, 0.0};
    camera.height = kHeight;
    return camera;
}

std::shared_ptr<Mesh> triangleMesh(const std::vector<glm::dvec2>& corners, double z,
                                   glm::vec3 color, float opacity) {
    auto mesh = std::make_shared<Mesh>();
    for (const glm::dvec2& c : corners) {
        mesh->positions.emplace_back(glm::vec2(c), static_cast<float>(z));
        mesh->normals.emplace_back(0, 0, 1);
    }
    for (unsigned i = 1; i + 1 < corners.size(); ++i)
        mesh->triangles.push_back({0, i, i + 1});
    mesh->color = color;
    mesh->opacity = opacity;
    return mesh;
}

// An axis-parallel rectangle [x0, x1] x [y0, y1] at depth z.
struct Rect {
    double x0, y0, x1, y1, z;
    glm::dvec3 color;
    double opacity;
    bool contains(glm::dvec2 p) const { return p.x > x0 && p.x < x1 && p.y > y0 && p.y < y1; }
    std::shared_ptr<Mesh> mesh() const {
        return triangleMesh({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, z, glm::vec3(color),
                            static_cast<float>(opacity));
    }
};

class Scene {
public:
    Scene() {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        capture_ = &network_.emplace<ImageCapture>("capture");
        complexity_ = &network_.emplace<ImageCapture>("complexity");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        network_.connect("compose.depthComplexity", "complexity.image");
        collect_->size().set({kPixels, kPixels});
        collect_->camera().set(orthographicCamera());
        compose_->property("terminationOpacity")->setJson(Json(1.0), "terminationOpacity");
        compose_->property("background")->setJson(Json::array({0.1, 0.2, 0.3, 1.0}), "background");
    }
    void setMeshes(const std::vector<std::shared_ptr<Mesh>>& meshes) {
        for (std::size_t i = 0; i < meshes.size(); ++i) {
            auto& input = network_.emplace<MeshInput>("m" + std::to_string(i));
            network_.connect(input.outport("mesh")->path(), "collect.meshes");
            input.set(meshes[i]);
        }
    }
    const Image& render(int samples) {
        collect_->property("samples")->setJson(Json(samples), "samples");
        network_.compile().run();
        return *capture_->image;
    }
    const Image& complexity() const { return *complexity_->image; }
    Json compositorStats() const { return compose_->statistics(); }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    ImageCapture* capture_;
    ImageCapture* complexity_;
};

const glm::dvec4 kBackground{0.1, 0.2, 0.3, 1.0};

// --- An opaque slanted edge against analytic coverage -------------------------------------

// The triangle's visible edge: the line through kEdgePoint along kEdgeDirection (a slope of
// -0.31, so the edge crosses pixels at every fraction); the triangle lies below it and its other
// corners are far outside the view.
const glm::dvec2 kEdgePoint{0.0, 0.1};
const glm::dvec2 kEdgeDirection = glm::normalize(glm::dvec2(1.0, -0.31));
const glm::dvec2 kEdgeNormal{-kEdgeDirection.y, kEdgeDirection.x};  // points away (up)
const glm::dvec3 kOpaqueColor{0.8, 0.5, 0.2};

double side(glm::dvec2 p) {
    return glm::dot(p - kEdgePoint, kEdgeNormal);
}

// The fraction of pixel (column, row) below the edge: the pixel square clipped by the half
// plane side < 0 (Sutherland-Hodgman against one line), its area by the shoelace formula.
double coverage(int column, int row) {
    const std::vector<glm::dvec2> square = {worldOf(column, row, 0, 0), worldOf(column, row, 1, 0),
                                            worldOf(column, row, 1, 1), worldOf(column, row, 0, 1)};
    std::vector<glm::dvec2> clipped;
    for (std::size_t i = 0; i < square.size(); ++i) {
        const glm::dvec2 a = square[i], b = square[(i + 1) % square.size()];
        const double sa = side(a), sb = side(b);
        if (sa < 0)
            clipped.push_back(a);
        if ((sa < 0) != (sb < 0))
            clipped.push_back(a + (b - a) * (sa / (sa - sb)));
    }
    double area = 0.0;
    for (std::size_t i = 0; i < clipped.size(); ++i) {
        const glm::dvec2 a = clipped[i], b = clipped[(i + 1) % clipped.size()];
        area += a.x * b.y - b.x * a.y;
    }
    return std::abs(area) / 2.0 / (kPixelWidth * kPixelWidth);
}

struct EdgeErrors {
    double edgeMean = 0, edgeMax = 0, interiorMax = 0;
};

EdgeErrors opaqueEdgeErrors(const Image& image) {
    const glm::dvec4 surface(facingColor(kOpaqueColor), 1.0);
    EdgeErrors e;
    int edgePixels = 0;
    for (int row = 0; row < kPixels; ++row) {
        for (int column = 0; column < kPixels; ++column) {
            const double c = coverage(column, row);
            const glm::dvec4 expected = c * surface + (1.0 - c) * kBackground;
            const glm::dvec4 got(image.color[std::size_t(row) * kPixels + column]);
            double error = 0.0;
            for (int k = 0; k < 4; ++k)
                error = std::max(error, std::abs(got[k] - expected[k]));
            if (c > 0.0 && c < 1.0) {
                e.edgeMean += error;
                e.edgeMax = std::max(e.edgeMax, error);
                ++edgePixels;
            } else {
                e.interiorMax = std::max(e.interiorMax, error);
            }
        }
    }
    EXPECT_GT(edgePixels, kPixels);  // the edge crosses the whole image
    e.edgeMean /= edgePixels;
    return e;
}

TEST(AntiAliasing, OpaqueEdgeConvergesToAnalyticCoverage) {
    Scene scene;
    const glm::dvec2 far = 20.0 * kEdgeDirection;
    scene.setMeshes(
        {triangleMesh({kEdgePoint - far, kEdgePoint - 20.0 * kEdgeNormal, kEdgePoint + far}, 0.0,
                      glm::vec3(kOpaqueColor), 1.0f)});
    // The largest colour difference across the edge, which bounds an edge pixel's error.
    const glm::dvec3 contrast = glm::abs(facingColor(kOpaqueColor) - glm::dvec3(kBackground));
    const double step = std::max({contrast.r, contrast.g, contrast.b});
    double lastMean = INFINITY;
    for (int samples : {1, 4, 16, 64}) {
        SCOPED_TRACE("samples " + std::to_string(samples));
        const EdgeErrors e = opaqueEdgeErrors(scene.render(samples));
        const double n = std::sqrt(double(samples));
        std::printf("samples %2d: edge pixels mean error %.5f max %.5f, interior max %.2g\n",
                    samples, e.edgeMean, e.edgeMax, e.interiorMax);
        // Pixels the edge does not cross see one surface at every sub-sample: the mean of
        // n^2 equal floats, exact to a few float roundings.
        EXPECT_LT(e.interiorMax, 1e-6);
        // An ordered n x n grid measures coverage in steps of 1/n^2, but along a slanted line
        // its error is that of n rows of n samples: at most about one sample row's share,
        // 1/n, of the step across the edge (plus the sample on the line itself).
        EXPECT_LE(e.edgeMax, step * (1.0 / n + 1.0 / samples) + 1e-6);
        // On average the error falls at least like 1/n: a factor 0.7 per doubling of n
        // leaves margin for where this one line happens to cross the grid.
        EXPECT_LT(e.edgeMean, 0.7 * lastMean);
        lastMean = e.edgeMean;
    }
    // The 64-sample image is within a hundredth of the step of the exact coverage on average
    // (measured: 0.0043 for a step of 0.87).
    EXPECT_LT(lastMean, step / 100.0);
}

// --- Overlapping transparent layers stay exact -------------------------------------------

// Three layers: a wide transparent red quad, a transparent green one crossing it (both with
// edges inside pixels, never through a sub-sample centre for 2 or 3 samples per axis), and an
// opaque blue one behind, whose edge is inside pixels too.
const std::vector<Rect> kLayers = {
    {-1.5 + 0.3 * kPixelWidth,
     -1.2 + 0.4 * kPixelWidth,
     1.0 + 0.7 * kPixelWidth,
     0.9 + 0.45 * kPixelWidth,
     0.5,
     {0.9, 0.2, 0.1},
     0.45},
    {-0.6 + 0.1 * kPixelWidth,
     -1.7 + 0.55 * kPixelWidth,
     1.6 + 0.6 * kPixelWidth,
     0.3 + 0.05 * kPixelWidth,
     1.0,
     {0.1, 0.8, 0.3},
     0.35},
    {-10.0, -10.0, 0.4 + 0.4 * kPixelWidth, 10.0, -1.0, {0.2, 0.3, 0.9}, 1.0},
};

// What sub-sample (i, j) of pixel (column, row) must show: its fragments through the CPU
// reference compositor with the colours quantised as the A-buffer stores them.
glm::dvec4 subSampleReference(int column, int row, int n, int i, int j) {
    const glm::dvec2 p = worldOf(column, row, (i + 0.5) / n, (j + 0.5) / n);
    std::vector<ReferenceFragment> fragments;
    glm::dvec4 opaque(0.0);
    double opaqueDepth = INFINITY;
    for (const Rect& r : kLayers) {
        if (!r.contains(p))
            continue;
        const double depth = kEyeZ - r.z;
        if (r.opacity >= 1.0) {
            opaque = glm::dvec4(facingColor(r.color), 1.0);
            opaqueDepth = depth;
        } else {
            fragments.push_back({depth, glm::clamp(facingColor(r.color), 0.0, 1.0), r.opacity});
        }
    }
    return compositeReferenceQuantized(fragments, opaque, opaqueDepth, kBackground);
}

TEST(AntiAliasing, OverlappingTransparentLayersStayExact) {
    Scene scene;
    std::vector<std::shared_ptr<Mesh>> meshes;
    for (const Rect& r : kLayers)
        meshes.push_back(r.mesh());
    scene.setMeshes(meshes);
    for (int samples : {1, 4, 9}) {
        SCOPED_TRACE("samples " + std::to_string(samples));
        const int n = static_cast<int>(std::lround(std::sqrt(samples)));
        const Image& image = scene.render(samples);
        ASSERT_EQ(image.width, kPixels);
        ASSERT_EQ(image.height, kPixels);
        double maxError = 0.0;
        int mixedPixels = 0;
        for (int row = 0; row < kPixels; ++row) {
            for (int column = 0; column < kPixels; ++column) {
                glm::dvec4 expected(0.0);
                bool mixed = false;
                const glm::dvec4 first = subSampleReference(column, row, n, 0, 0);
                for (int j = 0; j < n; ++j) {
                    for (int i = 0; i < n; ++i) {
                        const glm::dvec4 s = subSampleReference(column, row, n, i, j);
                        mixed = mixed || s != first;
                        expected += s;
                    }
                }
                expected /= double(n * n);
                mixedPixels += mixed ? 1 : 0;
                const glm::dvec4 got(image.color[std::size_t(row) * kPixels + column]);
                for (int k = 0; k < 4; ++k) {
                    const double error = std::abs(got[k] - expected[k]);
                    maxError = std::max(maxError, error);
                    // The resolve's float front-to-back sums against double precision (as in
                    // test_abuffer), and the float mean of at most 9 of them.
                    ASSERT_LT(error, 2e-5) << "pixel (" << column << ", " << row << ") channel "
                                           << k << ": " << got[k] << " expected " << expected[k];
                }
            }
        }
        std::printf("samples %d: %d pixels mix sub-samples of different layers, max error %.2g\n",
                    samples, mixedPixels, maxError);
        if (samples > 1) {
            EXPECT_GT(mixedPixels, 3 * kPixels);  // the edges really are anti-aliased
        }
        // The depth complexity stays at the image size, the largest sub-sample's count: two
        // transparent layers where they overlap.
        const Image& complexity = scene.complexity();
        ASSERT_EQ(complexity.width, kPixels);
        ASSERT_EQ(complexity.height, kPixels);
        float most = 0.0f;
        for (float d : complexity.depth)
            most = std::max(most, d);
        EXPECT_EQ(most, 2.0f);
        EXPECT_EQ(scene.compositorStats().value("samples", 0), samples);
    }
}

TEST(AntiAliasing, NearestSubSampleDepth) {
    // Half of pixel 16's columns see the opaque quad at depth 10 - 0.5, the rest nothing: the
    // pixel's depth is that of the surface, not a mean with infinity.
    Scene scene;
    const Rect r{-10.0, -10.0, 0.5 * kPixelWidth, 10.0, 0.5, {0.5, 0.5, 0.5}, 1.0};
    scene.setMeshes({r.mesh()});
    const Image& image = scene.render(4);
    for (int row = 0; row < kPixels; ++row) {
        EXPECT_NEAR(image.depth[std::size_t(row) * kPixels + 16], kEyeZ - 0.5, 1e-5);
        EXPECT_TRUE(std::isinf(image.depth[std::size_t(row) * kPixels + 17]));
        // The colour is half surface, half background.
        const glm::dvec4 expected = 0.5 * glm::dvec4(facingColor(r.color), 1.0) + 0.5 * kBackground;
        EXPECT_NEAR(image.color[std::size_t(row) * kPixels + 16].r, expected.r, 1e-6);
    }
}

TEST(AntiAliasing, SamplesMustBeASquare) {
    Scene scene;
    scene.setMeshes({Rect{-1, -1, 1, 1, 0, {0.5, 0.5, 0.5}, 0.5}.mesh()});
    try {
        scene.render(5);
        FAIL() << "samples 5 was accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("samples 5 is not a square"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace strata
