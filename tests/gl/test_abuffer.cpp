// The A-buffer on analytic scenes: screen-filling quads at known depths and opacities, seen by an
// orthographic camera along -z, so every pixel's fragment list is known exactly. The GPU image
// is compared with the double-precision reference compositor (algorithm/reference_compositor)
// fed the same 8-bit-quantised colours the A-buffer stores; what remains is float rounding in
// the front-to-back sums, hence the 2e-5 tolerance.

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "algorithm/reference_compositor.h"
#include "core/error.h"
#include "glsl/mesh/shading_constants.h"
#include "processors/mesh/mesh_appearance.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "render_fixture.h"
#include "test_layout_plugin.h"

namespace strata {
namespace {

using test::ImageCapture;
using test::MeshInput;

constexpr double kTolerance = 2e-5;
constexpr double kEyeZ = 10.0;

struct QuadSpec {
    double z;
    glm::dvec3 color;
    double opacity;
};

// Colour the shader produces for a surface facing the eye (N.V = 1), clamped for storage.
glm::dvec3 facingColor(glm::dvec3 c) {
    return glm::clamp(
        c * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE) + glm::dvec3(STRATA_SHADING_SPECULAR),
        0.0, 1.0);
}

std::shared_ptr<Mesh> quadMesh(const std::vector<QuadSpec>& quads, float opacity) {
    // Several quads in one mesh share the mesh's opacity; colours go per vertex.
    auto mesh = std::make_shared<Mesh>();
    for (const auto& q : quads) {
        const auto base = static_cast<unsigned>(mesh->positions.size());
        const float z = static_cast<float>(q.z);
        for (glm::vec2 c :
             {glm::vec2(-50, -50), glm::vec2(50, -50), glm::vec2(50, 50), glm::vec2(-50, 50)}) {
            mesh->positions.emplace_back(c, z);
            mesh->normals.emplace_back(0, 0, 1);
            mesh->colors.emplace_back(glm::vec3(q.color), 1.0f);
        }
        mesh->triangles.push_back({base, base + 1, base + 2});
        mesh->triangles.push_back({base, base + 2, base + 3});
    }
    mesh->opacity = opacity;
    return mesh;
}

// Shrinks the mesh's last quad (quadMesh's 100 x 100) to 2 x 2 around the axis.
void shrinkLastQuad(Mesh& mesh) {
    for (std::size_t v = mesh.positions.size() - 4; v < mesh.positions.size(); ++v) {
        auto& p = mesh.positions[v];
        p = glm::vec3(glm::vec2(p) / 50.0f, p.z);
    }
}

// The tests' orthographic camera looking down -z from kEyeZ, `height` high, moved sideways by
// `shift`.
Camera orthographicCamera(double height = 4.0, glm::dvec2 shift = glm::dvec2(0.0)) {
    Camera camera;
    camera.projection = Camera::Projection::Orthographic;
    camera.from = {shift.x, shift.y, kEyeZ};
    camera.to = {shift.x, shift.y, 0.0};
    camera.height = height;
    return camera;
}

struct Config {
    std::string layout = "linkedList";
    int pageSize = 8;
    int maxDepth = 64;
    std::string overflow = "nearest";
    int maxFragments = 128;
    double fragmentsPerPixel = 4.0;
    glm::ivec2 size{8, 6};
    glm::dvec4 background{0.0, 0.0, 0.0, 0.0};
};

// One mesh per quad (so each has its own opacity), in the given order.
class QuadScene {
public:
    explicit QuadScene(const Config& config) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        capture_ = &network_.emplace<ImageCapture>("capture");
        complexity_ = &network_.emplace<ImageCapture>("complexity");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        network_.connect("compose.depthComplexity", "complexity.image");
        configure(config);
    }

    void configure(const Config& c) {
        set(*collect_, "layout", c.layout);
        set(*collect_, "pageSize", c.pageSize);
        set(*collect_, "maxDepth", c.maxDepth);
        set(*collect_, "overflow", c.overflow);
        set(*collect_, "fragmentsPerPixel", c.fragmentsPerPixel);
        set(*compose_, "maxFragments", c.maxFragments);
        set(*compose_, "terminationOpacity", 1.0);
        set(*compose_, "background",
            Json::array({c.background.r, c.background.g, c.background.b, c.background.a}));
        collect_->size().set(c.size);
        collect_->camera().set(orthographicCamera());
    }

    void setQuads(const std::vector<QuadSpec>& quads) {
        while (inputs_.size() < quads.size()) {
            auto& input = network_.emplace<MeshInput>("q" + std::to_string(inputs_.size()));
            network_.connect(input.outport("mesh")->path(), "collect.meshes");
            inputs_.push_back(&input);
        }
        for (std::size_t i = 0; i < inputs_.size(); ++i) {
            inputs_[i]->set(i < quads.size() ? quadMesh({quads[i]}, float(quads[i].opacity))
                                             : quadMesh({}, 0.0f));
        }
    }

    void setMesh(std::shared_ptr<const Mesh> mesh) {
        if (inputs_.empty())
            setQuads({{0, {0, 0, 0}, 0.5}});
        inputs_[0]->set(std::move(mesh));
        for (std::size_t i = 1; i < inputs_.size(); ++i)
            inputs_[i]->set(quadMesh({}, 0.0f));
    }

    const Image& render() {
        network_.compile().run();
        return *capture_->image;
    }
    const Image& complexity() const { return *complexity_->image; }
    Json collectorStats() const { return collect_->statistics(); }
    Json compositorStats() const { return compose_->statistics(); }
    Network& network() { return network_; }

    template <typename T>
    static void set(Processor& p, const char* name, const T& value) {
        p.property(name)->setJson(Json(value), name);
    }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    ImageCapture* capture_;
    ImageCapture* complexity_;
    std::vector<MeshInput*> inputs_;
};

std::vector<ReferenceFragment> referenceFragments(const std::vector<QuadSpec>& quads,
                                                  glm::dvec4& opaqueColor, double& opaqueDepth) {
    std::vector<ReferenceFragment> fragments;
    opaqueColor = glm::dvec4(0.0);
    opaqueDepth = INFINITY;
    for (const auto& q : quads) {
        const double depth = kEyeZ - q.z;
        if (q.opacity >= 1.0) {
            if (depth < opaqueDepth) {
                opaqueDepth = depth;
                // The pre-pass keeps float colour, not clamped or quantised.
                opaqueColor =
                    glm::dvec4(q.color * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE) +
                                   glm::dvec3(STRATA_SHADING_SPECULAR),
                               1.0);
            }
        } else if (q.opacity > 0.0) {
            fragments.push_back({depth, facingColor(q.color), q.opacity});
        }
    }
    return fragments;
}

// 8-bit storage rounds to the nearest step, but a value exactly half-way may round either way
// (GLSL leaves it to the driver), so test data must stay clear of half steps.
bool nearHalfStep(double v) {
    const double scaled = v * 255.0;
    return std::abs(scaled - std::floor(scaled) - 0.5) < 1e-3;
}

glm::dvec4 reference(const std::vector<QuadSpec>& quads, const glm::dvec4& background,
                     std::size_t limit = 1u << 30) {
    glm::dvec4 opaqueColor;
    double opaqueDepth;
    auto fragments = referenceFragments(quads, opaqueColor, opaqueDepth);
    for (const auto& f : fragments) {
        for (double v : {f.color.r, f.color.g, f.color.b, f.alpha}) {
            EXPECT_FALSE(nearHalfStep(v)) << "test data " << v << " sits on a half step";
        }
    }
    const glm::dvec4 bg(glm::dvec3(background) * background.a, background.a);
    return compositeReferenceNearest(fragments, limit, opaqueColor, opaqueDepth, bg, true);
}

void expectUniform(const Image& image, const glm::dvec4& expected, double tolerance,
                   const std::string& what) {
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const glm::vec4 c = image.at(x, y);
            for (int k = 0; k < 4; ++k) {
                ASSERT_NEAR(c[k], expected[k], tolerance)
                    << what << ": pixel " << x << "," << y << " channel " << k;
            }
        }
    }
}

const std::vector<QuadSpec> kThree = {
    {1.0, {0.2, 0.4, 0.6}, 0.52}, {-1.0, {0.7, 0.1, 0.3}, 0.32}, {0.0, {0.1, 0.6, 0.2}, 0.6}};
const std::vector<QuadSpec> kWithOpaque = {{2.0, {0.2, 0.4, 0.6}, 0.4},
                                           {0.0, {0.5, 0.3, 0.1}, 1.0},  // hides what is behind
                                           {-1.0, {0.7, 0.1, 0.3}, 0.72},
                                           {1.0, {0.1, 0.6, 0.2}, 0.25}};
const std::vector<QuadSpec> kZeroAndOne = {
    {1.5, {0.9, 0.9, 0.9}, 0.0}, {1.0, {0.3, 0.2, 0.1}, 0.45}, {-2.0, {0.1, 0.2, 0.7}, 1.0}};

struct LayoutCase {
    const char* name;
    Config config;
};

std::vector<LayoutCase> layoutCases() {
    std::vector<LayoutCase> cases;
    cases.push_back({"linkedList", Config{}});
    for (int page : {1, 2, 4, 8, 16}) {
        Config c;
        c.layout = "pagedList";
        c.pageSize = page;
        cases.push_back({page == 1   ? "paged1"
                         : page == 2 ? "paged2"
                         : page == 4 ? "paged4"
                         : page == 8 ? "paged8"
                                     : "paged16",
                         c});
    }
    Config layered;
    layered.layout = "layered";
    layered.maxDepth = 16;
    cases.push_back({"layered", layered});
    Config counted;
    counted.layout = "counted";
    cases.push_back({"counted", counted});
    // A layout registered from outside the renderer (one C++ and one GLSL file).
    test::registerSlotsLayout();
    Config slots;
    slots.layout = "testSlots";
    cases.push_back({"pluginSlots", slots});
    return cases;
}

void PrintTo(const LayoutCase& c, std::ostream* out) {
    *out << c.name;
}

class EveryLayout : public ::testing::TestWithParam<LayoutCase> {};

TEST_P(EveryLayout, MatchesReference) {
    QuadScene scene(GetParam().config);
    for (const auto* quads : {&kThree, &kWithOpaque, &kZeroAndOne}) {
        scene.setQuads(*quads);
        expectUniform(scene.render(), reference(*quads, GetParam().config.background), kTolerance,
                      GetParam().name);
    }
}

TEST_P(EveryLayout, EveryDrawOrderGivesTheSameImage) {
    QuadScene scene(GetParam().config);
    std::vector<QuadSpec> quads = kWithOpaque;
    std::vector<int> order(quads.size());
    std::iota(order.begin(), order.end(), 0);
    std::vector<glm::vec4> first;
    do {
        std::vector<QuadSpec> permuted;
        for (int i : order)
            permuted.push_back(quads[static_cast<std::size_t>(i)]);
        scene.setQuads(permuted);
        const Image& image = scene.render();
        if (first.empty()) {
            first = image.color;
        } else {
            ASSERT_EQ(image.color, first) << "order differs";  // bit for bit
        }
    } while (std::next_permutation(order.begin(), order.end()));
}

TEST_P(EveryLayout, CoplanarFragmentsAreDeterministic) {
    QuadScene scene(GetParam().config);
    const QuadSpec a{0.0, {0.8, 0.1, 0.1}, 0.52}, b{0.0, {0.1, 0.1, 0.8}, 0.52};
    scene.setQuads({a, b});
    const std::vector<glm::vec4> ab = scene.render().color;
    scene.setQuads({b, a});
    EXPECT_EQ(scene.render().color, ab);
    expectUniform(scene.render(), reference({a, b}, GetParam().config.background), kTolerance,
                  "coplanar");
}

TEST_P(EveryLayout, ManyOverlappingTrianglesInOneDrawCall) {
    // 150 screen-filling quads in one mesh: every pixel receives 150 fragments from a single
    // draw, concurrently. The paged list's lock-free page allocation must neither lose nor
    // duplicate one; the depth complexity proves the count and the colour the contents.
    Config config = GetParam().config;
    config.maxFragments = 256;
    config.maxDepth = std::max(config.maxDepth, 160);
    config.size = {16, 16};
    QuadScene scene(config);
    std::vector<QuadSpec> quads;
    for (int i = 0; i < 150; ++i) {
        glm::dvec3 color(0.1 + 0.005 * i, 0.52, 0.9 - 0.005 * i);
        for (int k = 0; k < 3; ++k) {
            while (nearHalfStep(facingColor(color)[k]))
                color[k] += 0.001;
        }
        quads.push_back({-3.0 + 6.0 * i / 150.0, color, 0.04});
    }
    // Shuffle deterministically so the draw order is not the depth order.
    std::uint32_t seed = 7;
    for (std::size_t i = quads.size(); i > 1; --i) {
        seed = seed * 1664525u + 1013904223u;
        std::swap(quads[i - 1], quads[seed % i]);
    }
    scene.setMesh(quadMesh(quads, 0.04f));
    const Image& image = scene.render();
    for (const float count : scene.complexity().depth)
        ASSERT_EQ(count, 150.0f);
    expectUniform(image, reference(quads, config.background), 1e-4, GetParam().name);
    EXPECT_EQ(scene.compositorStats()["overflowPixels"], 0);
}

TEST_P(EveryLayout, OddSizesAndResize) {
    QuadScene scene(GetParam().config);
    scene.setQuads(kThree);
    for (glm::ivec2 size :
         {glm::ivec2(1, 1), glm::ivec2(7, 13), glm::ivec2(33, 5), glm::ivec2(16, 16)}) {
        Config c = GetParam().config;
        c.size = size;
        scene.configure(c);
        const Image& image = scene.render();
        ASSERT_EQ(image.width, size.x);
        ASSERT_EQ(image.height, size.y);
        expectUniform(image, reference(kThree, c.background), kTolerance,
                      std::to_string(size.x) + "x" + std::to_string(size.y));
    }
}

TEST_P(EveryLayout, AppendingGivesTheSameImageAsOneCapture) {
    QuadScene whole(GetParam().config);
    whole.setQuads(kWithOpaque);
    const std::vector<glm::vec4> expected = whole.render().color;

    // Two collectors: the second appends the last two quads to the first's fragment list.
    Network& n = whole.network();
    auto& second = n.emplace<FragmentCollector>("collect2");
    for (const char* p : {"layout", "pageSize", "maxDepth", "overflow", "camera", "size"}) {
        n.link(std::string("collect.") + p, std::string("collect2.") + p);
    }
    n.disconnect(n.outport("q2.mesh"), n.inport("collect.meshes"));
    n.disconnect(n.outport("q3.mesh"), n.inport("collect.meshes"));
    n.connect("q2.mesh", "collect2.meshes");
    n.connect("q3.mesh", "collect2.meshes");
    n.disconnect(n.outport("collect.fragments"), n.inport("compose.fragments"));
    n.connect("collect.fragments", "collect2.append");
    n.connect("collect2.fragments", "compose.fragments");
    (void)second;
    const Image& image = whole.render();
    for (std::size_t i = 0; i < expected.size(); ++i) {
        for (int k = 0; k < 4; ++k)
            ASSERT_NEAR(image.color[i][k], expected[i][k], kTolerance);
    }
}

// A camera move reuses last frame's storage (issue 11): after the first frame nothing is
// allocated and nothing re-rendered, though the fragment count changes from frame to frame
// (a small quad moves across the image), and each frame is the image a fresh collector gives.
TEST_P(EveryLayout, CameraMovesAllocateNothingAfterTheFirstFrame) {
    const Config config = GetParam().config;
    // Three quads over the whole view and a small one (2 x 2 of the 5.3 x 4 view) in one mesh.
    std::vector<QuadSpec> quads = kThree;
    quads.push_back({0.5, {0.3, 0.5, 0.7}, 0.42});
    auto small = quadMesh(quads, 0.42f);
    shrinkLastQuad(*small);
    auto frameCamera = [](int frame) {
        return orthographicCamera(4.0, {0.4 * frame, 0.1 * frame});
    };
    QuadScene scene(config);
    scene.setMesh(small);
    auto& collect = *static_cast<FragmentCollector*>(scene.network().find("collect"));
    std::uint64_t firstFragments = 0, lastFragments = 0;
    for (int frame = 0; frame < 6; ++frame) {
        collect.camera().set(frameCamera(frame));
        const Image image = scene.render();
        const Json stats = scene.collectorStats();
        (frame == 0 ? firstFragments : lastFragments) = stats["fragments"].get<std::uint64_t>();
        if (frame == 0) {
            EXPECT_GT(stats["bytesAllocatedThisFrame"].get<std::size_t>(), 0u);
        } else {
            EXPECT_EQ(stats["bytesAllocatedThisFrame"].get<std::size_t>(), 0u) << "frame " << frame;
        }
        EXPECT_EQ(stats["retries"].get<int>(), 0) << "frame " << frame;

        QuadScene fresh(config);
        fresh.setMesh(small);
        static_cast<FragmentCollector*>(fresh.network().find("collect"))
            ->camera()
            .set(frameCamera(frame));
        const Image& expected = fresh.render();
        ASSERT_EQ(image.color.size(), expected.color.size());
        for (std::size_t i = 0; i < image.color.size(); ++i) {
            ASSERT_EQ(image.color[i], expected.color[i]) << "frame " << frame << " pixel " << i;
        }
    }
    EXPECT_NE(firstFragments, lastFragments);  // the small quad left part of the view
}

INSTANTIATE_TEST_SUITE_P(Layouts, EveryLayout, ::testing::ValuesIn(layoutCases()),
                         [](const auto& row) { return std::string(row.param.name); });

std::vector<QuadSpec> eightQuads() {
    std::vector<QuadSpec> quads;
    for (int i = 0; i < 8; ++i) {
        quads.push_back({2.0 - 0.5 * i, {0.02 + 0.11 * i, 0.3, 0.81 - 0.1 * i}, 0.31 + 0.05 * i});
    }
    return quads;
}

TEST(ABufferOverflow, GlobalBufferStartsTinyAndGrows) {
    for (const char* layout : {"linkedList", "pagedList"}) {
        Config c;
        c.layout = layout;
        c.fragmentsPerPixel = 0.0;  // 64 nodes or pages to start with
        c.size = {32, 32};
        QuadScene scene(c);
        const auto quads = eightQuads();
        scene.setQuads(quads);
        expectUniform(scene.render(), reference(quads, c.background), kTolerance, layout);
        EXPECT_GE(scene.collectorStats()["retries"].get<int>(), 1) << layout;
        // The next frame fits at once.
        scene.setQuads(kThree);
        scene.render();
        EXPECT_EQ(scene.collectorStats()["retries"].get<int>(), 0) << layout;
    }
}

// A scene that grows from frame to frame (zooming in on a quad) is never rendered twice after
// the first frame: a frame that fills most of the buffer makes the next one start larger.
TEST(ABufferOverflow, GrowingSceneIsNotRenderedTwice) {
    for (const char* layout : {"linkedList", "pagedList"}) {
        Config c;
        c.layout = layout;
        c.fragmentsPerPixel = 0.0;  // 64 nodes or pages to start with
        c.size = {64, 48};
        QuadScene scene(c);
        auto mesh = quadMesh({{0.5, {0.3, 0.5, 0.7}, 0.42}}, 0.42f);
        shrinkLastQuad(*mesh);  // 2 x 2, a fifth of the 5.3 x 4 view
        scene.setMesh(mesh);
        auto& collect = *static_cast<FragmentCollector*>(scene.network().find("collect"));
        std::uint64_t first = 0, last = 0;
        int grown = 0;
        for (int frame = 0; frame < 10; ++frame) {
            // 16 % more covered pixels a frame.
            collect.camera().set(orthographicCamera(4.0 * std::pow(0.93, frame)));
            scene.render();
            const Json stats = scene.collectorStats();
            (frame == 0 ? first : last) = stats["fragments"].get<std::uint64_t>();
            grown += stats.value("grown", false) ? 1 : 0;
            if (frame == 0) {
                EXPECT_GE(stats["retries"].get<int>(), 1) << layout;
            } else {
                EXPECT_EQ(stats["retries"].get<int>(), 0) << layout << " frame " << frame;
            }
        }
        EXPECT_GT(last, 3 * first) << layout;
        EXPECT_GE(grown, 1) << layout;
    }
}

TEST(ABufferOverflow, OversizedBufferShrinksAfterSeveralFrames) {
    Config c;
    c.fragmentsPerPixel = 64.0;  // far more than the three fragments per pixel used
    QuadScene scene(c);
    scene.setQuads(kThree);
    auto& collect = *static_cast<FragmentCollector*>(scene.network().find("collect"));
    std::size_t before = 0;
    int shrunkAt = -1;
    for (int frame = 0; frame < 12 && shrunkAt < 0; ++frame) {
        collect.invalidate(InvalidationLevel::Output);
        scene.render();
        if (frame == 0)
            before = scene.collectorStats()["bytesAllocated"].get<std::size_t>();
        if (scene.collectorStats().value("shrunk", false))
            shrunkAt = frame;
    }
    // Hysteresis: not at once, but after eight frames in a row that used under a quarter.
    EXPECT_EQ(shrunkAt, 7);
    collect.invalidate(InvalidationLevel::Output);
    expectUniform(scene.render(), reference(kThree, c.background), kTolerance, "after shrink");
    EXPECT_LT(scene.collectorStats()["bytesAllocated"].get<std::size_t>(), before / 4);
}

TEST(ABufferOverflow, LayeredMaxDepthNearestKeepsTheNearestAndTheCoverage) {
    Config c;
    c.layout = "layered";
    c.maxDepth = 3;
    QuadScene scene(c);
    const auto quads = eightQuads();
    scene.setQuads(quads);
    const Image& image = scene.render();
    const glm::dvec4 expected = reference(quads, c.background, 3);
    // The tail's colour is an approximation computed in float from a sum of logs: 1e-4.
    expectUniform(image, expected, 1e-4, "layered nearest");
    // Coverage is exact: 1 - prod(1 - a) over all eight.
    double transmittance = 1.0;
    for (const auto& q : quads)
        transmittance *= 1.0 - quantizeUnorm8({0, 0, 0, q.opacity}).a;
    EXPECT_NEAR(image.at(0, 0).a, 1.0 - transmittance, 1e-5);
    EXPECT_EQ(scene.collectorStats()["fallback"], "linkedList");
    EXPECT_EQ(scene.compositorStats()["overflowPixels"], c.size.x * c.size.y);
    // And it is not the exact answer: the policy is visible in the numbers, not hidden.
    EXPECT_GT(glm::length(glm::dvec4(image.at(0, 0)) - reference(quads, c.background)), 1e-4);
}

TEST(ABufferOverflow, LayeredMaxDepthMarkPaintsTheMarkColour) {
    Config c;
    c.layout = "layered";
    c.maxDepth = 3;
    c.overflow = "mark";
    QuadScene scene(c);
    scene.setQuads(eightQuads());
    expectUniform(scene.render(), {1.0, 0.0, 1.0, 1.0}, 0.0, "mark");
    EXPECT_EQ(scene.compositorStats()["overflowPixels"], c.size.x * c.size.y);
    // Complexity still reports every fragment.
    EXPECT_EQ(scene.complexity().depth[0], 8.0f);
}

TEST(ABufferOverflow, ResolveLimitNearestAndMark) {
    for (const char* layout : {"linkedList", "pagedList", "counted"}) {
        Config c;
        c.layout = layout;
        c.maxFragments = 4;
        QuadScene scene(c);
        const auto quads = eightQuads();
        scene.setQuads(quads);
        expectUniform(scene.render(), reference(quads, c.background, 4), 1e-4, layout);
        EXPECT_EQ(scene.compositorStats()["overflowPixels"], c.size.x * c.size.y);
        c.overflow = "mark";
        scene.configure(c);
        expectUniform(scene.render(), {1.0, 0.0, 1.0, 1.0}, 0.0, layout);
    }
}

TEST(ABufferOverflow, NoOverflowMeansNoMarkedPixels) {
    Config c;
    c.overflow = "mark";
    QuadScene scene(c);
    scene.setQuads(kThree);
    expectUniform(scene.render(), reference(kThree, c.background), kTolerance, "no overflow");
    EXPECT_EQ(scene.compositorStats()["overflowPixels"], 0);
}

// Shader variants are compiled once for the life of a processor (issue 11): a second round of
// the same property changes (sort, layout) finds every variant it needs in the caches.
TEST(ABuffer, SwitchingBackCompilesNothing) {
    QuadScene scene(Config{});
    scene.setQuads(kThree);
    auto& network = scene.network();
    auto round = [&] {
        for (const char* layout : {"linkedList", "counted", "pagedList"}) {
            for (bool sort : {true, false}) {
                QuadScene::set(*network.find("collect"), "layout", layout);
                QuadScene::set(*network.find("compose"), "sort", sort);
                scene.render();
            }
        }
        return std::pair{scene.collectorStats()["shaderVariants"].get<std::size_t>(),
                         scene.compositorStats()["shaderVariants"].get<std::size_t>()};
    };
    const auto first = round();
    EXPECT_EQ(first.first, 4u);   // linked, counted (count and store passes), paged
    EXPECT_EQ(first.second, 6u);  // three layouts, sorted and not
    EXPECT_EQ(round(), first);
}

TEST(ABuffer, AllOpaqueSceneAllocatesNoABuffer) {
    QuadScene scene(Config{});
    scene.setQuads({{0.0, {0.5, 0.5, 0.5}, 1.0}});
    scene.render();
    EXPECT_EQ(scene.collectorStats()["bytesAllocated"], 0);
    EXPECT_EQ(scene.compositorStats()["fragments"], 0);
}

TEST(ABuffer, StatisticsCountFragmentsAndBytes) {
    Config c;
    c.layout = "counted";
    QuadScene scene(c);
    scene.setQuads(kThree);
    scene.render();
    const Json collector = scene.collectorStats();
    const Json compositor = scene.compositorStats();
    EXPECT_EQ(collector["fragments"], 3 * 8 * 6);
    EXPECT_EQ(compositor["fragments"], 3 * 8 * 6);
    EXPECT_EQ(compositor["maxDepthComplexity"], 3);
    EXPECT_DOUBLE_EQ(compositor["meanDepthComplexity"].get<double>(), 3.0);
    // Counted memory is exact: 8 bytes per fragment plus two words per pixel.
    EXPECT_EQ(collector["bytesUsed"], 3 * 8 * 6 * 8 + 2 * 4 * 8 * 6);
    EXPECT_TRUE(collector["gpuMilliseconds"].contains("store"));
}

// The registry refuses a second layout of a taken name and names the registered ones when asked
// for one that is not there.
TEST(ABuffer, LayoutRegistryErrorsNameTheLayouts) {
    test::registerSlotsLayout();
    try {
        ABufferLayouts::add({"linkedList", "again", [](const ABufferSettings&) {
                                 return std::unique_ptr<ABufferLayout>();
                             }});
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(), "A-buffer layout 'linkedList' is registered already");
    }
    try {
        ABufferLayouts::create("nope", ABufferSettings{});
        FAIL() << "expected Error";
    } catch (const Error& e) {
        EXPECT_STREQ(e.what(),
                     "unknown A-buffer layout 'nope' (layouts: linkedList, pagedList, "
                     "layered, counted, testSlots)");
    }
}

// A layout's parameters are declared with it: a name another layout declares, or a default
// outside its range, is refused and adds nothing.
TEST(ABuffer, LayoutParametersAreRefusedWhenTakenOrOutOfRange) {
    test::registerSlotsLayout();
    const auto none = [](const ABufferSettings&) { return std::unique_ptr<ABufferLayout>(); };
    const auto refusal = [&](ABufferParameter p) {
        try {
            ABufferLayouts::add({"testRefused", "refused", none, {std::move(p)}});
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("(added)");
    };
    EXPECT_EQ(refusal({"pageSize", "Page size", 8, 1, 16, ""}),
              "A-buffer layout 'testRefused': parameter 'pageSize' is declared by layout "
              "'pagedList' already");
    EXPECT_EQ(refusal({"testDepth", "Depth", 0, 1, 16, ""}),
              "A-buffer layout 'testRefused': parameter 'testDepth' needs a name and a default "
              "inside [min, max]");
    const std::vector<std::string> names = ABufferLayouts::names();
    EXPECT_EQ(std::count(names.begin(), names.end(), "testRefused"), 0);
    std::vector<std::string> parameters;
    for (const ABufferParameter& p : ABufferLayouts::parameters())
        parameters.push_back(p.name);
    EXPECT_EQ(parameters, (std::vector<std::string>{"pageSize", "maxDepth", "testSlots"}));
}

// The collector has a property for every declared parameter, with its range and help, and its
// value reaches the layout: two slots per pixel cannot hold three quads.
TEST(ABuffer, APluginLayoutsParameterIsACollectorProperty) {
    test::registerSlotsLayout();
    Config config;
    config.layout = "testSlots";
    QuadScene scene(config);
    Processor& collect = *scene.network().find("collect");
    const Json described = collect.property("testSlots")->describe();
    EXPECT_EQ(described["default"], 160);
    EXPECT_EQ(described["invalidates"], "resources");
    EXPECT_EQ(described["min"], 1);
    EXPECT_EQ(described["max"], 1024);
    EXPECT_EQ(described["help"], "Slots per pixel of the testSlots layout");
    scene.setQuads(kThree);
    expectUniform(scene.render(), reference(kThree, config.background), kTolerance, "160 slots");
    QuadScene::set(collect, "testSlots", 2);
    try {
        scene.render();
        ADD_FAILURE() << "expected Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("testSlots: more than 2 fragments in a pixel"),
                  std::string::npos)
            << e.what();
    }
}

// A compositor output that nothing reads (no connection, no reader outside the network) is not
// downloaded: the image carries only its texture, which holds exactly what a read output's
// pixels hold, and the statistics come from the resolve's counters all the same (issue 11).
TEST(ABuffer, OutputsNobodyReadsStayOnTheGpu) {
    Network network;
    auto& input = network.emplace<MeshInput>("mesh");
    auto& collect = network.emplace<FragmentCollector>("collect");
    auto& compose = network.emplace<HybridCompositor>("compose");
    network.connect("mesh.mesh", "collect.meshes");
    network.connect("collect.fragments", "compose.fragments");
    collect.size().set({8, 6});
    collect.camera().set(orthographicCamera());
    input.set(quadMesh(kThree, 0.5f));
    ExecutionPlan plan = network.compile({"compose"});
    plan.run();
    const auto* imagePort = static_cast<const ImageOutport*>(compose.outport("image"));
    const auto* complexityPort =
        static_cast<const ImageOutport*>(compose.outport("depthComplexity"));
    const auto gpuOnly = imagePort->getData();
    EXPECT_FALSE(gpuOnly->hasPixels());
    EXPECT_FALSE(complexityPort->getData()->hasPixels());
    ASSERT_TRUE(gpuOnly->texture);
    EXPECT_EQ(compose.statistics()["downloaded"]["image"], false);
    EXPECT_EQ(compose.statistics()["fragments"], 3 * 8 * 6);
    EXPECT_EQ(compose.statistics()["maxDepthComplexity"], 3);
    EXPECT_DOUBLE_EQ(compose.statistics()["meanDepthComplexityCovered"].get<double>(), 3.0);
    const auto texels = gpuOnly->texture->download<glm::vec4>(GL_RGBA, GL_FLOAT);

    compose.outport("image")->setReadOutside(true);
    compose.outport("depthComplexity")->setReadOutside(true);
    compose.invalidate(InvalidationLevel::Output);
    plan.run();
    const auto read = imagePort->getData();
    ASSERT_TRUE(read->hasPixels());
    EXPECT_EQ(compose.statistics()["downloaded"]["image"], true);
    for (int y = 0; y < 6; ++y) {
        for (int x = 0; x < 8; ++x)  // the texture's rows run bottom up
            ASSERT_EQ(read->at(x, y), texels[std::size_t(5 - y) * 8 + x]) << x << "," << y;
    }
    for (const float count : complexityPort->getData()->depth)
        EXPECT_EQ(count, 3.0f);
}

// The mesh GPU cache is keyed by geometry: a MeshAppearance change makes a new Mesh object with
// the same triangles, which finds them on the GPU; nothing is uploaded or allocated again.
TEST(ABuffer, RestylingUploadsNoGeometry) {
    Network network;
    auto& input = network.emplace<MeshInput>("mesh");
    auto& look = network.emplace<MeshAppearance>("look");
    auto& collect = network.emplace<FragmentCollector>("collect");
    network.emplace<HybridCompositor>("compose");
    auto& capture = network.emplace<ImageCapture>("capture");
    network.connect("mesh.mesh", "look.input");
    network.connect("look.output", "collect.meshes");
    network.connect("collect.fragments", "compose.fragments");
    network.connect("compose.image", "capture.image");
    collect.size().set({8, 6});
    collect.camera().set(orthographicCamera());
    input.set(quadMesh(kThree, 0.5f));
    QuadScene::set(look, "opacity", 0.5);
    ExecutionPlan plan = network.compile();
    plan.run();
    EXPECT_EQ(collect.statistics()["geometryUploads"], 1);
    const Image first = *capture.image;
    for (double opacity : {0.3, 0.5, 0.7}) {
        QuadScene::set(look, "opacity", opacity);
        plan.run();
        const Json stats = collect.statistics();
        EXPECT_EQ(stats["geometryUploads"], 1) << opacity;
        EXPECT_EQ(stats["bytesAllocatedThisFrame"], 0) << opacity;
    }
    // The restyled copy draws with its own material: the same opacity gives the same image.
    QuadScene::set(look, "opacity", 0.5);
    plan.run();
    EXPECT_EQ(capture.image->color, first.color);
}

}  // namespace
}  // namespace strata
