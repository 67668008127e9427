// Opaque mesh rendering through the real processors (FragmentCollector -> HybridCompositor) on
// analytic scenes whose exact image is known, compared pixel by pixel with a double-precision
// CPU evaluation of the same shading model.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "core/network.h"
#include "core/processor_factory.h"
#include "glsl/mesh/shading_constants.h"
#include "hybrid/hybrid_module.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"

#include "render_fixture.h"

namespace strata {
namespace {

using test::ImageCapture;
using test::MeshInput;
using test::quad;

struct Scene {
    Network network;
    MeshInput& input = network.emplace<MeshInput>("input");
    FragmentCollector& collect = network.emplace<FragmentCollector>("collect");
    HybridCompositor& compose = network.emplace<HybridCompositor>("compose");
    ImageCapture& capture = network.emplace<ImageCapture>("capture");
    Scene() {
        network.connect("input.mesh", "collect.meshes");
        network.connect("collect.fragments", "compose.fragments");
        network.connect("compose.image", "capture.image");
    }
    const Image& render() {
        network.compile().run();
        return *capture.image;
    }
};

// Blinn-Phong headlight in double precision: the reference for the shader.
glm::dvec3 headlight(glm::dvec3 base, double nDotV) {
    nDotV = std::abs(nDotV);
    return base * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * nDotV) +
           glm::dvec3(STRATA_SHADING_SPECULAR * std::pow(nDotV, STRATA_SHADING_SHININESS));
}

TEST(OpaqueRender, OrthographicQuadIsExact) {
    Scene s;
    s.input.set(quad(1.0, 0.0, {0.2f, 0.5f, 0.9f}));
    Camera camera;
    camera.projection = Camera::Projection::Orthographic;
    camera.from = {0, 0, 4};
    camera.height = 4.0;  // the quad covers the middle half of the image
    s.collect.camera().set(camera);
    s.collect.size().set({64, 48});
    const Image& image = s.render();
    ASSERT_EQ(image.width, 64);
    ASSERT_EQ(image.height, 48);

    // Facing the eye: N.V = 1 everywhere. Float shading maths against the double reference:
    // 1e-5 covers single-precision rounding of pow() and the sums.
    const glm::dvec3 expected = headlight({0.2, 0.5, 0.9}, 1.0);
    const double pixelWorld = 4.0 / 48;
    int covered = 0;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const double wx = (x + 0.5 - 32) * pixelWorld, wy = (24 - y - 0.5) * pixelWorld;
            const glm::vec4 c = image.at(x, y);
            const float d = image.depth[static_cast<std::size_t>(y) * image.width + x];
            if (std::abs(wx) < 1 - pixelWorld && std::abs(wy) < 1 - pixelWorld) {
                ++covered;
                ASSERT_NEAR(c.r, expected.r, 1e-5) << x << "," << y;
                ASSERT_NEAR(c.g, expected.g, 1e-5) << x << "," << y;
                ASSERT_NEAR(c.b, expected.b, 1e-5) << x << "," << y;
                ASSERT_FLOAT_EQ(c.a, 1.0f);
                ASSERT_NEAR(d, 4.0f, 1e-6) << x << "," << y;  // eye plane to z = 0
            } else if (std::abs(wx) > 1 + pixelWorld || std::abs(wy) > 1 + pixelWorld) {
                // Default background: opaque black.
                ASSERT_EQ(c, glm::vec4(0, 0, 0, 1)) << x << "," << y;
                ASSERT_TRUE(std::isinf(d)) << x << "," << y;
            }
        }
    }
    EXPECT_GT(covered, 450);  // about 23 x 23 pixels strictly inside
}

TEST(OpaqueRender, PerspectiveQuadMatchesCpuReference) {
    Scene s;
    s.input.set(quad(2.0, 0.0, {0.9f, 0.3f, 0.1f}));
    Camera camera;
    camera.from = {0.3, -0.2, 3.0};
    camera.to = {0, 0, 0};
    camera.fovY = 60;
    s.collect.camera().set(camera);
    const int w = 40, h = 30;
    s.collect.size().set({w, h});
    const Image& image = s.render();

    const glm::dmat4 inverse =
        glm::inverse(camera.projectionMatrix(double(w) / h) * camera.viewMatrix());
    int compared = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            // Ray through the pixel centre, intersected with z = 0 in double precision.
            const glm::dvec2 ndc((x + 0.5) / w * 2 - 1, 1 - (y + 0.5) / h * 2);
            glm::dvec4 farPoint = inverse * glm::dvec4(ndc, 1.0, 1.0);
            const glm::dvec3 dir = glm::normalize(glm::dvec3(farPoint) / farPoint.w - camera.from);
            const double t = -camera.from.z / dir.z;
            const glm::dvec3 hit = camera.from + t * dir;
            if (std::abs(hit.x) > 1.9 || std::abs(hit.y) > 1.9)
                continue;
            const double nDotV = glm::dot(glm::dvec3(0, 0, 1), -dir);
            const glm::dvec3 expected = headlight({0.9, 0.3, 0.1}, nDotV);
            const glm::vec4 c = image.at(x, y);
            // Interpolated float positions and the pow() of the specular term: 2e-4.
            ASSERT_NEAR(c.r, expected.r, 2e-4) << x << "," << y;
            ASSERT_NEAR(c.g, expected.g, 2e-4) << x << "," << y;
            ASSERT_NEAR(c.b, expected.b, 2e-4) << x << "," << y;
            ASSERT_NEAR(image.depth[static_cast<std::size_t>(y) * w + x], t, 1e-4 * t);
            ++compared;
        }
    }
    EXPECT_GT(compared, 600);
}

TEST(OpaqueRender, NearerSurfaceWinsWhateverTheDrawOrder) {
    for (int order = 0; order < 2; ++order) {
        Network network;
        auto& a = network.emplace<MeshInput>("a");
        auto& b = network.emplace<MeshInput>("b");
        auto& collect = network.emplace<FragmentCollector>("collect");
        network.emplace<HybridCompositor>("compose");
        auto& capture = network.emplace<ImageCapture>("capture");
        network.connect(order == 0 ? "a.mesh" : "b.mesh", "collect.meshes");
        network.connect(order == 0 ? "b.mesh" : "a.mesh", "collect.meshes");
        network.connect("collect.fragments", "compose.fragments");
        network.connect("compose.image", "capture.image");
        a.set(quad(1.0, 0.5, {1, 0, 0}));   // nearer
        b.set(quad(1.0, -0.5, {0, 1, 0}));  // behind
        collect.size().set({16, 16});
        network.compile().run();
        const glm::vec4 centre = capture.image->at(8, 8);
        // Red in front: red gets the diffuse term, green only the white specular highlight.
        EXPECT_GT(centre.r, centre.g + 0.5f) << "order " << order;
    }
}

TEST(OpaqueRender, CameraChangeRerunsOnlyCaptureAndResolve) {
    Scene s;
    s.input.set(quad(1.0, 0.0, {1, 1, 1}));
    s.collect.size().set({8, 8});
    const ExecutionPlan plan = s.network.compile();
    plan.run();
    Camera moved = s.collect.camera().get();
    moved.orbit(10, 0);
    s.collect.camera().set(moved);
    const RunStatistics stats = plan.run();
    EXPECT_FALSE(stats.didRun("input"));
    EXPECT_TRUE(stats.didRun("collect"));
    EXPECT_TRUE(stats.didRun("compose"));
}

TEST(OpaqueRender, BackgroundIsPremultiplied) {
    Scene s;
    s.input.set(quad(0.1, 0.0, {1, 1, 1}));
    s.collect.size().set({8, 8});
    s.compose.property("background")->setJson(Json::array({1.0, 0.5, 0.25, 0.5}), "bg");
    const Image& image = s.render();
    EXPECT_EQ(image.at(0, 0), glm::vec4(0.5f, 0.25f, 0.125f, 0.5f));
}

// MeshAppearance's colouring modes against their definition (issue 30): material is the
// uniform colour; vertexColors interpolates the mesh's colours across each triangle; scalar maps
// each vertex's scalar through scalarMap first, then interpolates. The quad faces the eye of an
// orthographic camera, so each pixel's expected colour is the headlight at N.V = 1 of the
// barycentric mix of its triangle's vertex colours, computed here in double precision. Each
// restyle (another mode, another colour) of the same network gives the new definition's image.
TEST(OpaqueRender, MeshAppearanceColouringModesAgainstTheirDefinition) {
    Network network;
    auto& input = network.emplace<MeshInput>("input");
    ProcessorFactory factory;
    registerHybridModule(factory);
    Processor& look = network.add(factory.create("MeshAppearance", "look"));
    auto& collect = network.emplace<FragmentCollector>("collect");
    network.emplace<HybridCompositor>("compose");
    auto& capture = network.emplace<ImageCapture>("capture");
    network.connect("input.mesh", "look.input");
    network.connect("look.output", "collect.meshes");
    network.connect("collect.fragments", "compose.fragments");
    network.connect("compose.image", "capture.image");
    auto mesh = quad(1.0, 0.0, {0.3f, 0.3f, 0.3f});
    const std::vector<glm::dvec3> vertexColors = {
        {0.9, 0.1, 0.1}, {0.1, 0.9, 0.1}, {0.1, 0.1, 0.9}, {0.8, 0.8, 0.2}};
    for (const auto& c : vertexColors)
        mesh->colors.emplace_back(glm::vec3(c), 1.0f);
    mesh->scalars = {0.0f, 1.0f, 0.5f, 0.25f};
    input.set(mesh);
    Camera camera;
    camera.projection = Camera::Projection::Orthographic;
    camera.from = {0, 0, 4};
    camera.height = 4.0;
    collect.camera().set(camera);
    collect.size().set({64, 48});
    // scalar: red at 0 to blue at 1.
    look.property("scalarMap")
        ->setJson(Json::parse(R"({"range": [0, 1], "points": [[0, 1, 0, 0, 1], [1, 0, 0, 1, 1]]})"),
                  "scalarMap");
    const auto scalarColor = [](double s) { return glm::dvec3(1.0 - s, 0.0, s); };

    // The colour the definition gives at world (x, y) inside the quad: the quad's triangles are
    // (0, 1, 2) below the diagonal y = x and (0, 2, 3) above it.
    const glm::dvec2 corner[4] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    const auto mix = [&](const std::vector<glm::dvec3>& at, double x, double y) {
        const int a = 0, b = y <= x ? 1 : 2, c = y <= x ? 2 : 3;
        const glm::dvec2 p(x, y), v0 = corner[b] - corner[a], v1 = corner[c] - corner[a],
                                  v2 = p - corner[a];
        const double den = v0.x * v1.y - v1.x * v0.y;
        const double wb = (v2.x * v1.y - v1.x * v2.y) / den, wc = (v0.x * v2.y - v2.x * v0.y) / den;
        return (1.0 - wb - wc) * at[a] + wb * at[b] + wc * at[c];
    };
    std::vector<glm::dvec3> mapped;
    for (float s : mesh->scalars)
        mapped.push_back(scalarColor(s));

    const struct {
        const char* colorBy;
        Json color;
        std::function<glm::dvec3(double, double)> base;
    } modes[] = {
        {"material", Json::array({0.2, 0.6, 0.4}),
         [](double, double) { return glm::dvec3(0.2, 0.6, 0.4); }},
        {"vertexColors", Json::array({0.2, 0.6, 0.4}),
         [&](double x, double y) { return mix(vertexColors, x, y); }},
        {"scalar", Json::array({0.2, 0.6, 0.4}),
         [&](double x, double y) { return mix(mapped, x, y); }},
        {"material", Json::array({0.7, 0.1, 0.5}),
         [](double, double) { return glm::dvec3(0.7, 0.1, 0.5); }},
    };
    const double pixelWorld = 4.0 / 48;
    for (std::size_t m = 0; m < std::size(modes); ++m) {
        SCOPED_TRACE(std::string(modes[m].colorBy) + " " + modes[m].color.dump());
        look.property("colorBy")->setJson(modes[m].colorBy, "colorBy");
        look.property("color")->setJson(modes[m].color, "color");
        network.compile().run();
        const Image& image = *capture.image;
        double worst = 0;
        int covered = 0;
        for (int y = 0; y < image.height; ++y) {
            for (int x = 0; x < image.width; ++x) {
                const double wx = (x + 0.5 - 32) * pixelWorld, wy = (24 - y - 0.5) * pixelWorld;
                if (std::abs(wx) >= 1 - pixelWorld || std::abs(wy) >= 1 - pixelWorld)
                    continue;
                ++covered;
                // Unclamped, as the float image is (a PNG clamps when it is written).
                const glm::dvec3 expected = headlight(modes[m].base(wx, wy), 1.0);
                const glm::vec4 c = image.at(x, y);
                worst = std::max({worst, std::abs(c.r - expected.r), std::abs(c.g - expected.g),
                                  std::abs(c.b - expected.b)});
            }
        }
        EXPECT_GT(covered, 450);
        // Float interpolation of the colours at the pixel centres against the double mix.
        EXPECT_LT(worst, 1e-4);
    }
}

}  // namespace
}  // namespace strata
