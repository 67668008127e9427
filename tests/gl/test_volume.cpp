// Volume ray casting merged with the A-buffer, against closed-form answers.
//
// Most scenes are seen by an orthographic camera at z = 10 looking down -z (ray depth
// t = 10 - z), so every pixel's ray crosses the same material; fragments are screen-filling
// quads whose stored colour is known exactly (headlight shading, 8-bit quantisation, as in
// test_abuffer.cpp). The reference is exact emission-absorption in double precision
// (volume_fixture.h). Unless a test says otherwise the tolerance is 2e-5: float rounding of a
// few hundred front-to-back steps (each about 1e-7), well below one 8-bit step (4e-3).

#include <gtest/gtest.h>

#include <iostream>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/execution_plan.h"
#include "core/logging.h"
#include "gl/context.h"
#include "gl/shader.h"
#include "gl/shader_source.h"
#include "gl/state.h"
#include "processors/volume/volume_appearance.h"
#include "render/volume_raycaster.h"
#include "volume_fixture.h"

namespace strata {
namespace {

using namespace test;

constexpr double kTolerance = 2e-5;

void expectPixel(const Image& image, int x, int y, const glm::dvec4& expected, double tolerance,
                 const std::string& what) {
    const glm::vec4 c = image.at(x, y);
    for (int k = 0; k < 4; ++k) {
        ASSERT_NEAR(c[k], expected[k], tolerance)
            << what << ": pixel " << x << "," << y << " channel " << k;
    }
}

void expectUniform(const Image& image, const glm::dvec4& expected, double tolerance,
                   const std::string& what) {
    for (int y = 0; y < image.height; ++y)
        for (int x = 0; x < image.width; ++x)
            expectPixel(image, x, y, expected, tolerance, what);
}

double maxError(const Image& image, const glm::dvec4& expected) {
    double e = 0.0;
    for (const auto& c : image.color)
        for (int k = 0; k < 4; ++k)
            e = std::max(e, std::abs(double(c[k]) - expected[k]));
    return e;
}

// ---- The slab: constant extinction between two transparent quads --------------------------

// 4 x 4 x 9 voxels of spacing 1 spanning world z in [-4, 4] (t in [6, 14]), x and y in
// [-1.5, 1.5], wider than the view.
std::shared_ptr<Volume> slabVolume(float value = 1.0f) {
    return makeVolume({4, 4, 9}, {-1.5, -1.5, -4.0}, glm::dvec3(1.0),
                      [=](int, int, int) { return value; });
}

const glm::dvec3 kSlabColor(0.2, 0.5, 0.8);
const glm::dvec3 kFrontColor(0.7, 0.2, 0.1), kBackColor(0.1, 0.3, 0.6);
constexpr double kSlabAlpha = 0.05;

TEST(VolumeSlab, ConstantExtinctionIsExactAtEverySamplingRate) {
    VolumeScene scene(2, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    scene.setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    const double sigma = extinction(kSlabAlpha, 1.0, 1.0);
    const glm::dvec4 expected = exactComposite(
        {{6.0, 14.0, sigma, kSlabColor}},
        {{5.0, storedFragment(kFrontColor, 0.35)}, {15.0, storedFragment(kBackColor, 0.6)}},
        scene.background());
    for (double rate : {0.25, 0.5, 1.0, 2.0, 3.7, 8.0}) {
        scene.setVolume(
            0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, rate)));
        expectUniform(scene.render(), expected, kTolerance, "rate " + std::to_string(rate));
    }
    const Json stats = scene.compose().statistics();
    EXPECT_EQ(stats["volumes"], 1);
    EXPECT_EQ(stats["volumeRays"], 64);
    // Rate 8 over 8 voxels: 64 steps per ray.
    EXPECT_EQ(stats["volumeSamples"], 64 * 64);
}

// Extinction that varies along the ray: 8 x 8 x 17 voxels of spacing 0.5 (t in [6, 14]) holding
// v = k (the z index), and a transfer function whose opacity rises linearly from 0.02 at v = 0
// to 0.8 at v = 16. The value is linear in z, so trilinear interpolation reproduces it exactly,
// and the optical depth has the closed form
//   tau = opacityScale / h * L * (F(1 - a0) - F(1 - a1)) / (a1 - a0),  F(w) = w - w ln w.
// The midpoint rule over steps of dt then errs by O(dt^2).
struct RampSlab {
    double h = 0.5, a0 = 0.02, a1 = 0.8, scale = 0.1;
    std::shared_ptr<Volume> volume(double rate) const {
        auto v = makeVolume({8, 8, 17}, {-1.75, -1.75, -4.0}, glm::dvec3(h),
                            [](int, int, int k) { return float(k); });
        return styled(v, rampStyle({0.0, 16.0}, kSlabColor, a0, a1, rate, scale));
    }
    double opticalDepth() const {
        auto F = [](double w) { return w - w * std::log(w); };
        return scale / h * 8.0 * (F(1.0 - a0) - F(1.0 - a1)) / (a1 - a0);
    }
};

TEST(VolumeSlab, VaryingExtinctionConvergesAtSecondOrder) {
    const RampSlab ramp;
    VolumeScene scene(2, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    scene.setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    // The same transmittance and colour as the ramp, as one homogeneous medium.
    const glm::dvec4 expected = exactComposite(
        {{6.0, 14.0, ramp.opticalDepth() / 8.0, kSlabColor}},
        {{5.0, storedFragment(kFrontColor, 0.35)}, {15.0, storedFragment(kBackColor, 0.6)}},
        scene.background());
    std::vector<double> steps, errors;
    for (double rate : {0.25, 0.5, 1.0, 2.0, 4.0, 8.0}) {
        scene.setVolume(0, ramp.volume(rate));
        const double error = maxError(scene.render(), expected);
        steps.push_back(ramp.h / rate);
        errors.push_back(error);
        std::printf("rate %5.2f  step %.4f  max error %.3g\n", rate, ramp.h / rate, error);
    }
    for (std::size_t i = 1; i < errors.size(); ++i)
        EXPECT_LT(errors[i], errors[i - 1]) << i;
    // Rates 0.25 to 4: the finest, 8, is within a factor of a few of float rounding (1e-6).
    const double order =
        observedOrder({steps.begin(), steps.end() - 1}, {errors.begin(), errors.end() - 1});
    std::printf("observed order %.3f\n", order);
    EXPECT_GT(order, 1.8);
    EXPECT_LT(order, 2.2);
    EXPECT_LT(errors.back(), 1e-5);
}

// A transparent quad inside the constant slab: with step splitting the image is exact for any
// step; without it the quad is composited at the end of its step, an O(dt) error.
TEST(VolumeSlab, FragmentInsideTheSlabIsExactWithSplittingAndFirstOrderWithout) {
    VolumeScene scene(3, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    scene.setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    const glm::dvec3 insideColor(0.9, 0.8, 0.1);
    // t = 9.501: just past a grid line of every step 2^-n <= 1/2, so the distance to the end
    // of its step is almost the whole step.
    const double tInside = 9.501;
    scene.setMesh(2, quadAt(10.0 - tInside, insideColor, 0.45));
    const double sigma = extinction(kSlabAlpha, 1.0, 1.0);
    const glm::dvec4 expected = exactComposite({{6.0, 14.0, sigma, kSlabColor}},
                                               {{5.0, storedFragment(kFrontColor, 0.35)},
                                                {tInside, storedFragment(insideColor, 0.45)},
                                                {15.0, storedFragment(kBackColor, 0.6)}},
                                               scene.background());
    std::vector<double> steps, errors;
    for (double rate : {2.0, 4.0, 8.0, 16.0}) {
        scene.setVolume(
            0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, rate)));
        VolumeScene::set(scene.compose(), "stepSplitting", true);
        expectUniform(scene.render(), expected, kTolerance, "split, rate " + std::to_string(rate));
        VolumeScene::set(scene.compose(), "stepSplitting", false);
        steps.push_back(1.0 / rate);
        errors.push_back(maxError(scene.render(), expected));
        std::printf("no splitting: rate %5.2f  max error %.3g\n", rate, errors.back());
    }
    const double order = observedOrder(steps, errors);
    std::printf("observed order without splitting %.3f\n", order);
    EXPECT_GT(order, 0.8);
    EXPECT_LT(order, 1.2);
    EXPECT_GT(errors.front(), 50 * kTolerance);
}

TEST(VolumeSlab, MovingAFragmentWithinOneStepChangesTheImageOnlyAsTheExactAnswerDoes) {
    VolumeScene scene(1, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    const glm::dvec3 insideColor(0.9, 0.8, 0.1);
    const double sigma = extinction(kSlabAlpha, 1.0, 1.0);
    // Rate 1: the step [9, 10] of the grid; the quad moves through it.
    scene.setVolume(
        0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, 1.0)));
    std::vector<glm::dvec4> images, exact, unsplit;
    const std::vector<double> depths = {9.05, 9.25, 9.5, 9.75, 9.95};
    for (double t : depths) {
        scene.setMesh(0, quadAt(10.0 - t, insideColor, 0.45));
        exact.push_back(exactComposite({{6.0, 14.0, sigma, kSlabColor}},
                                       {{t, storedFragment(insideColor, 0.45)}},
                                       scene.background()));
        VolumeScene::set(scene.compose(), "stepSplitting", true);
        images.push_back(glm::dvec4(scene.render().at(3, 3)));
        VolumeScene::set(scene.compose(), "stepSplitting", false);
        unsplit.push_back(glm::dvec4(scene.render().at(3, 3)));
    }
    double worstUnsplit = 0;
    for (std::size_t i = 0; i < depths.size(); ++i) {
        for (int k = 0; k < 4; ++k) {
            EXPECT_NEAR(images[i][k], exact[i][k], kTolerance) << "depth " << depths[i];
            worstUnsplit = std::max(worstUnsplit, std::abs(unsplit[i][k] - exact[i][k]));
            if (i == 0)
                continue;
            // The bound: the change between two positions is the exact change to within the
            // two images' tolerances.
            EXPECT_NEAR(images[i][k] - images[i - 1][k], exact[i][k] - exact[i - 1][k],
                        2 * kTolerance)
                << "from " << depths[i - 1] << " to " << depths[i];
        }
    }
    // Without splitting the fragment sits at the step's end wherever it really is.
    EXPECT_GT(worstUnsplit, 1e-3);
}

TEST(VolumeSlab, RaysStopAtOpaqueGeometry) {
    VolumeScene scene(2, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    // Opaque, inside the slab at t = 11: the material behind it must not count.
    const glm::dvec3 wall(0.5, 0.3, 0.1);
    scene.setMesh(1, quadAt(-1.0, wall, 1.0));
    scene.setVolume(
        0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, 1.3)));
    // The pre-pass keeps its float colour (not quantised).
    const glm::dvec4 opaque(
        wall * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE) + STRATA_SHADING_SPECULAR, 1.0);
    const Image& image = scene.render();
    expectUniform(image,
                  exactComposite({{6.0, 11.0, extinction(kSlabAlpha, 1.0, 1.0), kSlabColor}},
                                 {{5.0, storedFragment(kFrontColor, 0.35)}, {11.0, opaque}},
                                 scene.background()),
                  kTolerance, "opaque wall");
    for (float d : image.depth)
        EXPECT_NEAR(d, 11.0, 1e-5);
}

// ---- Iso surfaces ---------------------------------------------------------------------------

// v = 4 z + 16 over z in [-4, 4] (16 x 16 x 33 voxels of spacing 0.25, wider than the view),
// and a transfer function that is
// opaque below the iso value and clear above it: the camera, above, sees an opaque surface at
// the plane v = iso. With shading on, its gradient faces the eye, so it must look exactly like
// an opaque quad of the same colour there (the pre-pass shades it with the same constants).
TEST(VolumeIsoSurface, OpacityOneActsLikeAnOpaqueSurfaceAtTheIsoValue) {
    const double iso = 16.3, zIso = (iso - 16.0) / 4.0;
    const glm::dvec3 color(0.6, 0.4, 0.2);
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction.range = {0.0, 32.0};
    style->transferFunction.points = {{iso, glm::dvec4(color, 1.0)},
                                      {iso + 0.01, glm::dvec4(color, 0.0)}};
    style->samplingRate = 2.0;
    style->shading = true;
    auto volume = styled(makeVolume({16, 16, 33}, {-1.875, -1.875, -4.0}, glm::dvec3(0.25),
                                    [](int, int, int k) { return float(k); }),
                         style);

    const glm::dvec3 frontColor(0.1, 0.7, 0.3);
    VolumeScene withVolume(2, 1), withMesh(2, 0);
    for (auto* s : {&withVolume, &withMesh}) {
        s->setCamera(orthoCamera(), {8, 8});
        s->setMesh(0, quadAt(3.0, frontColor, 0.4));
    }
    withVolume.setVolume(0, volume);
    // Behind the surface: must not show.
    withVolume.setMesh(1, quadAt(-2.0, glm::dvec3(1.0, 0.0, 1.0), 0.5));
    withMesh.setMesh(1, quadAt(zIso, color, 1.0));
    const Image& a = withVolume.render();
    const Image& b = withMesh.render();
    const double dt = 0.25 / style->samplingRate;
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
            expectPixel(a, x, y, glm::dvec4(b.at(x, y)), kTolerance, "iso surface");
            // The output depth is where the opacity reaches 0.99: within half a step of the
            // iso plane (the step whose midpoint is past it becomes opaque at its start).
            ASSERT_NEAR(a.depth[std::size_t(y) * 8 + x], 10.0 - zIso, dt / 2 + 1e-4);
        }
    }
}

// ---- Several volumes ------------------------------------------------------------------------

// Two boxes overlapping along the ray, with their own grids (spacing 0.5 and 1, so their own
// reference lengths and steps): B alone on t in [7, 9], both on [9, 11], A alone on [11, 13].
struct TwoBoxes {
    const glm::dvec3 colorA{0.9, 0.2, 0.1}, colorB{0.1, 0.3, 0.9};
    const double alphaA = 0.1, alphaB = 0.15;
    std::shared_ptr<Volume> a(double rate) const {  // z in [-3, 1]
        return styled(makeVolume({8, 8, 9}, {-1.75, -1.75, -3.0}, glm::dvec3(0.5),
                                 [](int, int, int) { return 1.0f; }),
                      rampStyle({0, 2}, colorA, alphaA, alphaA, rate));
    }
    std::shared_ptr<Volume> b(double rate) const {  // z in [-1, 3]
        return styled(makeVolume({4, 4, 5}, {-1.5, -1.5, -1.0}, glm::dvec3(1.0),
                                 [](int, int, int) { return 1.0f; }),
                      rampStyle({0, 2}, colorB, alphaB, alphaB, rate));
    }
    std::vector<Medium> media() const {
        return {{9.0, 13.0, extinction(alphaA, 1.0, 0.5), colorA},
                {7.0, 11.0, extinction(alphaB, 1.0, 1.0), colorB}};
    }
};

TEST(VolumeMultiple, OverlappingVolumesAreIntegratedTogetherInAnyInputOrder) {
    const TwoBoxes boxes;
    VolumeScene scene(1, 2);
    scene.setCamera(orthoCamera(), {8, 8});
    // A fragment inside the overlap.
    const glm::dvec3 quadColor(0.8, 0.8, 0.2);
    scene.setMesh(0, quadAt(0.0, quadColor, 0.3));
    const std::vector<Layer> layers = {{10.0, storedFragment(quadColor, 0.3)}};
    const glm::dvec4 expected = exactComposite(boxes.media(), layers, scene.background());
    for (double rate : {0.5, 2.0}) {
        scene.setVolume(0, boxes.a(rate));
        scene.setVolume(1, boxes.b(rate));
        const Image first = scene.render();
        expectUniform(first, expected, kTolerance, "A, B at rate " + std::to_string(rate));
        scene.setVolume(0, boxes.b(rate));
        scene.setVolume(1, boxes.a(rate));
        EXPECT_EQ(scene.render().color, first.color) << "B, A differs (bit for bit)";
    }
    // Compositing one volume after the other (all of B, then A with the fragment) would be
    // visibly wrong here.
    glm::dvec4 wrong = exactComposite({boxes.media()[1]}, {}, glm::dvec4(0.0));
    wrong += (1.0 - wrong.a) * exactComposite({boxes.media()[0]}, layers, scene.background());
    EXPECT_GT(glm::length(wrong - expected), 0.02);
    EXPECT_EQ(scene.compose().statistics()["volumes"], 2);
}

// ---- Cameras --------------------------------------------------------------------------------

const glm::dvec3 kBoxColor(0.3, 0.7, 0.4);
constexpr double kBoxAlpha = 0.08;

// A 9 x 9 x 9 box of spacing 1 around the origin: world [-4, 4]^3.
std::shared_ptr<Volume> centredBox(double rate) {
    return styled(makeVolume({9, 9, 9}, glm::dvec3(-4.0), glm::dvec3(1.0),
                             [](int, int, int) { return 1.0f; }),
                  rampStyle({0, 2}, kBoxColor, kBoxAlpha, kBoxAlpha, rate));
}

Camera perspective(glm::dvec3 from, double nearPlane) {
    Camera c;
    c.from = from;
    c.to = from + glm::dvec3(0.0, 0.0, -1.0);
    c.fovY = 60.0;
    c.nearPlane = nearPlane;
    c.farPlane = 100.0;
    return c;
}

// Every pixel against its own exact ray: the box from where the ray enters it (or the near
// plane) to where it leaves, plus the given fragments along that ray.
void expectPerPixel(VolumeScene& scene, const Camera& camera, glm::ivec2 size, const Volume& box,
                    const std::function<std::vector<Layer>(const Ray&)>& layersOf, double tolerance,
                    const std::string& what, int* checked = nullptr) {
    const Image& image = scene.render();
    const double sigma = extinction(kBoxAlpha, 1.0, 1.0);
    int count = 0;
    for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
            const Ray ray = pixelRay(camera, size, x, y);
            glm::dvec2 span = volumeSpan(box, ray);
            span.x = std::max(span.x, ray.tNear);
            std::vector<Medium> media;
            if (span.x < span.y)
                media.push_back({span.x, span.y, sigma, kBoxColor});
            bool skip = false;
            std::vector<Layer> layers = layersOf(ray);
            for (const auto& l : layers)
                skip = skip || l.t < 0;  // flagged: too close to a half step
            if (skip)
                continue;
            ++count;
            expectPixel(image, x, y, exactComposite(media, layers, scene.background()), tolerance,
                        what);
            if (::testing::Test::HasFatalFailure())
                return;
        }
    }
    if (checked)
        *checked = count;
}

TEST(VolumeCamera, InsideTheVolume) {
    VolumeScene scene(1, 1);
    const Camera camera = perspective({0.5, -0.25, 1.0}, 0.1);
    const glm::ivec2 size(16, 12);
    scene.setCamera(camera, size);
    const auto box = centredBox(2.0);
    scene.setVolume(0, box);
    // A quad inside the volume too, in front of the camera.
    const glm::dvec3 quadColor(0.9, 0.3, 0.6);
    scene.setMesh(0, quadAt(-2.0, quadColor, 0.4));
    int checked = 0;
    // Its stored colour depends on N.V; the exact fragment is flagged (t < 0) where 8-bit
    // rounding could go either way.
    expectPerPixel(
        scene, camera, size, *box,
        [&](const Ray& ray) {
            const double t = (-2.0 - ray.origin.z) / ray.dir.z;
            const double facing = -ray.dir.z;
            glm::dvec4 c = storedFragment(quadColor, 0.4, facing);
            const glm::dvec3 shaded =
                quadColor * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * facing) +
                glm::dvec3(STRATA_SHADING_SPECULAR * std::pow(facing, STRATA_SHADING_SHININESS));
            for (int k = 0; k < 3; ++k) {
                const double scaled = std::clamp(shaded[k], 0.0, 1.0) * 255.0;
                if (std::abs(scaled - std::floor(scaled) - 0.5) < 0.01)
                    return std::vector<Layer>{{-1.0, c}};
            }
            return std::vector<Layer>{{t, c}};
        },
        kTolerance, "camera inside", &checked);
    EXPECT_GT(checked, 150);  // of 192: few rays are near a half step
}

// The default camera (at z = 5) inside a volume with no mesh to look at: the image is the
// volume seen from inside, which is almost never what a new user meant, so a warning names the
// camera and the data's bounds (issue 25).
TEST(VolumeCamera, InsideEveryVolumeWithNoMeshIsWarnedAbout) {
    VolumeScene scene(0, 1);
    scene.collect().size().set({16, 16});
    scene.setVolume(0, styled(makeVolume({16, 16, 16}, glm::dvec3(-8.0), glm::dvec3(1.0),
                                         [](int, int, int) { return 1.0f; }),
                              rampStyle({0, 2}, kBoxColor, kBoxAlpha, kBoxAlpha, 1.0)));
    std::vector<std::string> warnings;
    const auto previous = Log::setSink([&](const LogMessage& m) {
        if (m.level == LogLevel::Warn)
            warnings.push_back(m.source + ": " + m.text);
    });
    scene.render();
    scene.collect().camera().set(perspective({0.0, 0.0, 40.0}, 0.1));  // outside: no warning
    scene.render();
    Log::setSink(previous);
    ASSERT_EQ(warnings.size(), 1u);
    EXPECT_EQ(warnings[0],
              "HybridCompositor 'compose': the camera is inside every volume's box, so the view "
              "starts inside the data (the camera is at (0, 0, 5) looking at (0, 0, 0), the data "
              "spans (-8, -8, -8) to (7, 7, 7); set the collector's fit to see it whole)");
}

// ---- A followed run: progress and cancel inside the compositor (issue 24) --------------------

// A run that the editor or Python follows resolves by bands of rows with a safe point after
// each: the image is the one unfollowed run gives, bit for bit, including the last band that
// the frame's height cuts short (37 rows); Cancel stops it inside the resolve and leaves the
// compositor able to run again.
TEST(VolumeFollowedRun, ResolvesByBandsToTheSameImageAndStopsInside) {
    VolumeScene scene(1, 1);
    const glm::ivec2 size(40, 37);
    scene.setCamera(perspective({0.5, -0.25, 12.0}, 0.1), size);
    scene.setVolume(0, centredBox(2.0));
    scene.setMesh(0, quadAt(-2.0, glm::dvec3(0.9, 0.3, 0.6), 0.4, 3.0));
    const Image plain = scene.render();
    ASSERT_EQ(plain.color.size(), std::size_t(40 * 37));
    ASSERT_NE(plain.color.front(), plain.color[20 * 40 + 20]);  // background, box and quad
    runCheckpoint(0.5, "outside");  // outside a run: nothing to tell, nothing to stop

    std::vector<double> fractions;
    RunControl control;
    control.cancelled = [] { return false; };
    control.progress = [&](const Processor& p, double fraction, const std::string& stage) {
        EXPECT_EQ(p.identifier(), "compose");
        EXPECT_EQ(stage, "resolve");
        fractions.push_back(fraction);
    };
    scene.compose().invalidate(InvalidationLevel::Output);
    scene.network().compile().run(control);
    ASSERT_EQ(fractions.size(), 5u);  // 37 rows in work groups of 8: five bands
    for (std::size_t i = 1; i < fractions.size(); ++i)
        EXPECT_GT(fractions[i], fractions[i - 1]);
    EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
    EXPECT_EQ(scene.render().color, plain.color);
    EXPECT_EQ(scene.render().depth, plain.depth);

    // Cancel after the second band: the run stops there, the compositor stays invalid and the
    // next run gives the whole image again.
    int bands = 0;
    control.progress = [&](const Processor&, double, const std::string&) { ++bands; };
    control.cancelledInside = [&] { return bands >= 2; };
    scene.compose().invalidate(InvalidationLevel::Output);
    try {
        scene.network().compile().run(control);
        ADD_FAILURE() << "the run was not cancelled";
    } catch (const RunCancelled& e) {
        EXPECT_STREQ(e.what(),
                     "the run was cancelled during the resolve of processor 'compose' "
                     "(HybridCompositor)");
    }
    EXPECT_EQ(bands, 2);
    EXPECT_FALSE(scene.compose().isValid());
    EXPECT_EQ(scene.render().color, plain.color);
    EXPECT_TRUE(scene.compose().statistics()["gpuMilliseconds"].contains("resolve"));
}

// A tiled frame (tiles of 16 x 12 pixels on a 40 x 37 frame: 3 x 4 tiles, the last row and
// column cut short) is the untiled image bit for bit, in either tile order, with the rays'
// jitter on (a pixel's jitter is its place in the frame's, not in its tile's); a followed run
// reports each tile and Cancel stops after the tile it is in, leaving the network able to run.
TEST(VolumeTiles, EqualTheUntiledFrameAndStopBetweenTiles) {
    VolumeScene scene(1, 1);
    const glm::ivec2 size(40, 37);
    scene.setCamera(perspective({0.5, -0.25, 12.0}, 0.1), size);
    scene.setVolume(0, centredBox(2.0));
    scene.setMesh(0, quadAt(-2.0, glm::dvec3(0.9, 0.3, 0.6), 0.4, 3.0));
    VolumeScene::set(scene.compose(), "jitter", true);
    const Image plain = scene.render();
    const Json untiled = scene.compose().statistics();
    EXPECT_FALSE(untiled.contains("tiles"));

    VolumeScene::set(scene.collect(), "tileSize", Json::array({16, 12}));
    for (const char* order : {"centreFirst", "rows"}) {
        VolumeScene::set(scene.collect(), "tileOrder", order);
        const Image tiled = scene.render();
        EXPECT_EQ(tiled.color, plain.color) << order;
        EXPECT_EQ(tiled.depth, plain.depth) << order;
        const Json stats = scene.compose().statistics();
        EXPECT_EQ(stats["tiles"], 12) << order;
        EXPECT_EQ(stats["fragments"], untiled["fragments"]) << order;
        EXPECT_EQ(stats["volumeSamples"], untiled["volumeSamples"]) << order;
        EXPECT_EQ(stats["volumeRays"], untiled["volumeRays"]) << order;
        const Json capture = scene.collect().statistics();
        EXPECT_EQ(capture["tilesCaptured"], 12) << order;
        EXPECT_EQ(capture["exactTiles"], true) << order;
    }

    std::vector<std::string> stages;
    RunControl control;
    control.cancelled = [] { return false; };
    control.progress = [&](const Processor& p, double, const std::string& stage) {
        EXPECT_EQ(p.identifier(), "compose");
        stages.push_back(stage);
    };
    control.cancelledInside = [&] { return stages.size() >= 3; };
    scene.collect().invalidate(InvalidationLevel::Output);
    try {
        scene.network().compile().run(control);
        ADD_FAILURE() << "the run was not cancelled";
    } catch (const RunCancelled& e) {
        EXPECT_STREQ(e.what(),
                     "the run was cancelled during the resolve of tile 3/12 of processor 'compose' "
                     "(HybridCompositor)");
    }
    EXPECT_EQ(stages, (std::vector<std::string>{"resolve of tile 1/12", "resolve of tile 2/12",
                                                "resolve of tile 3/12"}));
    EXPECT_FALSE(scene.compose().isValid());
    EXPECT_EQ(scene.render().color, plain.color);
}

// Hands on the collector's tiled list with a capture that, like a GPU whose storage block is
// too small, throws ABufferFull for a tile of more than `limit` capture pixels.
struct TightStorage : Processor {
    TightStorage(std::string id, int pixelLimit)
        : Processor(std::move(id)), limit(pixelLimit), in("fragments", "the list"), out("out") {
        addPort(in);
        addPort(out);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo i{"TightStorage", "Tight storage", "Test", "A small GPU"};
        return i;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        auto list = std::make_shared<FragmentList>(*in.getData());
        auto capture = list->captureTile;
        list->captureTile = [this, capture](TileRect tile) {
            if (tile.size.x * tile.size.y > limit) {
                ++refused;
                throw ABufferFull("no room for " + std::to_string(tile.size.x) + "x" +
                                  std::to_string(tile.size.y));
            }
            return capture(tile);
        };
        out.setData(list);
    }
    int limit, refused = 0;
    FragmentListInport in;
    FragmentListOutport out;
};

// A tile whose fragments find no room is split in four (on whole pixels: 2 x 2 sub-samples
// each here) and the quarters take its place in the order; the image stays the untiled one.
TEST(VolumeTiles, ATileThatDoesNotFitIsSplit) {
    VolumeScene scene(1, 1);
    const glm::ivec2 size(24, 18);
    scene.setCamera(perspective({0.5, -0.25, 12.0}, 0.1), size);
    scene.setVolume(0, centredBox(2.0));
    scene.setMesh(0, quadAt(-2.0, glm::dvec3(0.9, 0.3, 0.6), 0.4, 3.0));
    VolumeScene::set(scene.collect(), "samples", 4);
    const Image plain = scene.render();

    auto& tight = scene.network().emplace<TightStorage>("tight", 12 * 9 * 4);
    scene.network().disconnect(*scene.collect().outport("fragments"),
                               *scene.compose().inport("fragments"));
    scene.network().connect("collect.fragments", "tight.fragments");
    scene.network().connect("tight.out", "compose.fragments");
    VolumeScene::set(scene.collect(), "tileSize",
                     Json::array({24, 9}));  // two tiles, 48 x 18 sub-samples
    const Image split = scene.render();
    EXPECT_EQ(split.color, plain.color);
    EXPECT_EQ(split.depth, plain.depth);
    EXPECT_EQ(tight.refused, 2);
    EXPECT_EQ(scene.compose().statistics()["tiles"], 8);
    EXPECT_EQ(scene.compose().statistics()["tileSplits"], 2);

    // Nothing fits at all: the error says so, with the tile of one pixel.
    tight.limit = 0;
    tight.invalidate(InvalidationLevel::Output);
    try {
        scene.render();
        ADD_FAILURE() << "nothing fitted, yet it rendered";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("no room for 2x2 (in a tile of one pixel)"),
                  std::string::npos)
            << e.what();
    }
}

// The camera inside a closed transparent box mesh, [-6, 6]^3, with the volume in front of it:
// only the walls ahead of the camera are stored; each ray meets exactly one.
TEST(VolumeCamera, InsideATransparentMesh) {
    auto walls = std::make_shared<Mesh>();
    const float e = 6.0f;
    const glm::vec3 corners[8] = {{-e, -e, -e}, {e, -e, -e}, {e, e, -e}, {-e, e, -e},
                                  {-e, -e, e},  {e, -e, e},  {e, e, e},  {-e, e, e}};
    const int faces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 2, 6, 5}};
    const glm::vec3 normals[6] = {{0, 0, 1},  {0, 0, -1}, {0, 1, 0},
                                  {0, -1, 0}, {1, 0, 0},  {-1, 0, 0}};
    for (int f = 0; f < 6; ++f) {
        const auto base = static_cast<unsigned>(walls->positions.size());
        for (int k = 0; k < 4; ++k) {
            walls->positions.push_back(corners[faces[f][k]]);
            walls->normals.push_back(normals[f]);
        }
        walls->triangles.push_back({base, base + 1, base + 2});
        walls->triangles.push_back({base, base + 2, base + 3});
    }
    const glm::dvec3 wallColor(0.5, 0.5, 0.9);
    walls->color = glm::vec3(wallColor);
    walls->opacity = 0.45f;

    VolumeScene scene(1, 1);
    const Camera camera = perspective({0.0, 0.0, 5.0}, 0.1);
    const glm::ivec2 size(16, 16);
    scene.setCamera(camera, size);
    const auto box = centredBox(1.0);
    scene.setVolume(0, box);
    scene.setMesh(0, walls);
    int checked = 0;
    expectPerPixel(
        scene, camera, size, *box,
        [&](const Ray& ray) {
            // The wall the ray leaves the box mesh through.
            double tWall = INFINITY;
            glm::dvec3 normal(0.0);
            for (int a = 0; a < 3; ++a) {
                if (ray.dir[a] == 0.0)
                    continue;
                const double t = ((ray.dir[a] > 0 ? e : -e) - ray.origin[a]) / ray.dir[a];
                if (t < tWall) {
                    tWall = t;
                    normal = glm::dvec3(0.0);
                    normal[a] = 1.0;
                }
            }
            const double facing = std::abs(glm::dot(normal, ray.dir));
            const glm::dvec3 shaded =
                wallColor * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * facing) +
                glm::dvec3(STRATA_SHADING_SPECULAR * std::pow(facing, STRATA_SHADING_SHININESS));
            const glm::dvec4 c = storedFragment(wallColor, 0.45, facing);
            for (int k = 0; k < 3; ++k) {
                const double scaled = std::clamp(shaded[k], 0.0, 1.0) * 255.0;
                if (std::abs(scaled - std::floor(scaled) - 0.5) < 0.01)
                    return std::vector<Layer>{{-1.0, c}};
            }
            // A ray through a wall's edge may hit the neighbouring wall in float: skip the seams.
            for (int a = 0; a < 3; ++a) {
                const double p = ray.origin[a] + tWall * ray.dir[a];
                if (normal[a] == 0.0 && std::abs(std::abs(p) - e) < 1e-3)
                    return std::vector<Layer>{{-1.0, c}};
            }
            return std::vector<Layer>{{tWall, c}};
        },
        kTolerance, "inside a mesh", &checked);
    EXPECT_GT(checked, 200);  // of 256: few rays are near a half step or a seam
}

TEST(VolumeCamera, NearPlaneCutsTheVolume) {
    VolumeScene scene(0, 1);
    // The box's front face is 6 from the eye; the near plane at 7.5 cuts into it, as it cuts
    // the meshes.
    const Camera camera = perspective({0.3, 0.2, 10.0}, 7.5);
    const glm::ivec2 size(16, 12);
    scene.setCamera(camera, size);
    const auto box = centredBox(2.0);
    scene.setVolume(0, box);
    expectPerPixel(
        scene, camera, size, *box, [](const Ray&) { return std::vector<Layer>{}; }, kTolerance,
        "near plane");
}

// A sheared, rotated grid (as m4_TotalDensity.cube has): the box is a parallelepiped.
TEST(VolumeCamera, ObliqueGridIsCastInItsOwnFrame) {
    auto box = makeVolume({6, 5, 7}, {-2.0, -1.5, -3.0}, {0.8, 0.9, 1.0},
                          [](int, int, int) { return 1.0f; });
    const double c = std::cos(0.4), s = std::sin(0.4);
    box->orientation = glm::dmat3(glm::dvec3(c, s, 0.0), glm::normalize(glm::dvec3(-s, c, 0.3)),
                                  glm::normalize(glm::dvec3(0.2, -0.1, 1.0)));
    box->style = rampStyle({0, 2}, kBoxColor, kBoxAlpha, kBoxAlpha, 1.5);
    VolumeScene scene(0, 1);
    const Camera camera = perspective({0.5, 0.5, 9.0}, 0.1);
    const glm::ivec2 size(20, 16);
    scene.setCamera(camera, size);
    scene.setVolume(0, box);
    const Image& image = scene.render();
    const double sigma = extinction(kBoxAlpha, 1.0, referenceLength(*box));
    int inside = 0;
    for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
            const Ray ray = pixelRay(camera, size, x, y);
            const glm::dvec2 span = volumeSpan(*box, ray);
            std::vector<Medium> media;
            if (span.x < span.y) {
                media.push_back({span.x, span.y, sigma, kBoxColor});
                ++inside;
            }
            expectPixel(image, x, y, exactComposite(media, {}, scene.background()), kTolerance,
                        "oblique");
        }
    }
    EXPECT_GT(inside, 40);
    EXPECT_LT(inside, size.x * size.y);
}

// ---- Opacity correction ---------------------------------------------------------------------

// glsl/raycast/opacity.glsl on the GPU against -expm1(r log1p(-a)) in double, for step ratios
// r from 1e-4 to 1e4 and opacities from 1e-6 to 1 - 1e-6 (both given to the GPU as floats, and
// to the reference as the same floats). The tolerance on the relative error of the corrected
// opacity, 1e-6, is about 8 float ulps (llvmpipe reaches 1.6e-7): the series are good to 1e-9;
// what remains is float rounding and, outside the series' ranges, the GPU's own log and exp,
// whose accuracy GLSL leaves to the driver.
TEST(VolumeOpacityCorrection, AccurateForStepRatiosFromATenThousandthToTenThousand) {
    gl::Context::shared().makeCurrent();
    gl::ShaderSearchPath::addDirectory(STRATA_TEST_GLSL_DIR);
    const gl::Program program = gl::Program::compute("test_volume/opacity_correction.comp");
    std::vector<glm::vec2> inputs;
    const std::vector<float> alphas = {1e-6f, 1e-5f, 1e-4f, 1e-3f,  0.01f,    0.05f,
                                       0.1f,  0.2f,  0.3f,  0.45f,  0.5f,     0.55f,
                                       0.7f,  0.9f,  0.99f, 0.999f, 0.99999f, 0.999999f};
    for (float a : alphas) {
        for (int e = -16; e <= 16; ++e)
            inputs.emplace_back(a, float(std::pow(10.0, e / 4.0)));
    }
    gl::Buffer in, out;
    in.allocate(inputs);
    out.allocate(inputs.size() * sizeof(glm::vec2));
    in.bindBase(GL_SHADER_STORAGE_BUFFER, 0);
    out.bindBase(GL_SHADER_STORAGE_BUFFER, 1);
    program.use();
    program.set("count", static_cast<unsigned>(inputs.size()));
    program.dispatchCovering(glm::uvec3(static_cast<unsigned>(inputs.size()), 1, 1));
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    const auto results = out.download<glm::vec2>();
    double worstStable = 0, worstNaive = 0;
    std::size_t worstAt = 0;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
        const double a = inputs[i].x, r = inputs[i].y;
        const double reference = -std::expm1(r * std::log1p(-a));
        const double stable = std::abs(results[i].x - reference) / reference;
        const double naive = std::abs(results[i].y - reference) / reference;
        if (stable > worstStable) {
            worstStable = stable;
            worstAt = i;
        }
        worstNaive = std::max(worstNaive, naive);
        EXPECT_LE(stable, 1e-6) << "alpha " << a << " ratio " << r << ": " << results[i].x
                                << " against " << reference;
    }
    std::printf("worst relative error %.3g at alpha %g ratio %g; naive 1 - pow(1 - a, r): %.3g\n",
                worstStable, inputs[worstAt].x, inputs[worstAt].y, worstNaive);
    // The naive formula is far off for small ratios and small opacities: what the stable form
    // is for.
    EXPECT_GT(worstNaive, 1e-2);
}

// ---- Empty space, jitter --------------------------------------------------------------------

// A sparse volume: two small blobs in a 48^3 grid; the transfer function is clear below 0.3.
std::shared_ptr<Volume> blobs(double rate) {
    auto v = makeVolume({48, 48, 48}, glm::dvec3(-2.4), glm::dvec3(0.1), [](int i, int j, int k) {
        auto blob = [&](glm::dvec3 c, double r) {
            const glm::dvec3 p(i, j, k);
            return std::exp(-glm::dot(p - c, p - c) / (r * r));
        };
        return float(blob({14, 20, 30}, 5.0) + 0.8 * blob({34, 28, 12}, 4.0));
    });
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction.range = {0.0, 1.0};
    style->transferFunction.points = {{0.3, {0.9, 0.6, 0.2, 0.0}}, {1.0, {1.0, 0.9, 0.8, 0.6}}};
    style->samplingRate = rate;
    style->shading = true;
    return styled(v, style);
}

TEST(VolumeEmptySpace, SkippingChangesNothingButTheWork) {
    VolumeScene scene(1, 1);
    Camera camera = perspective({1.0, 0.7, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    scene.setCamera(camera, {48, 40});
    scene.setMesh(0, quadAt(0.2, glm::dvec3(0.3, 0.6, 0.9), 0.3, 1.2));
    scene.setVolume(0, blobs(2.0));
    for (bool jitter : {false, true}) {
        VolumeScene::set(scene.compose(), "jitter", jitter);
        VolumeScene::set(scene.compose(), "emptySpaceSkipping", false);
        const Image full = scene.render();
        const Json fullStats = scene.compose().statistics();
        VolumeScene::set(scene.compose(), "emptySpaceSkipping", true);
        const Image& skipped = scene.render();
        const Json skipStats = scene.compose().statistics();
        // Bit for bit: the skipped steps are whole grid steps of opacity 0.
        EXPECT_EQ(skipped.color, full.color) << "jitter " << jitter;
        EXPECT_EQ(skipped.depth, full.depth) << "jitter " << jitter;
        EXPECT_GT(skipStats["volumeSkippedSteps"].get<double>(),
                  0.5 * fullStats["volumeSamples"].get<double>());
        EXPECT_LT(skipStats["volumeSamples"].get<double>(),
                  0.5 * fullStats["volumeSamples"].get<double>());
    }
}

// The march tests no bricks between events; it ends where the ray leaves the box of the
// non-empty bricks, and the outer loop skips what lies in front of and behind that box.
TEST(VolumeEmptySpace, OutsideTheBoxOfNonEmptyBricksIsSkipped) {
    VolumeScene scene(1, 1);
    Camera camera = perspective({0.6, 0.4, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    scene.setCamera(camera, {40, 32});
    scene.setMesh(0, quadAt(0.2, glm::dvec3(0.3, 0.6, 0.9), 0.3, 1.2));
    // A 40^3 grid, clear but for a cube of 6^3 voxels near one corner.
    auto corner =
        makeVolume({40, 40, 40}, glm::dvec3(-2.0), glm::dvec3(0.1), [](int i, int j, int k) {
            const bool in = i >= 28 && i < 34 && j >= 4 && j < 10 && k >= 20 && k < 26;
            return in ? 1.0f : 0.0f;
        });
    // Clear below 0.3, as for the blobs: the zero voxels' bricks are empty.
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction.range = {0.0, 1.0};
    style->transferFunction.points = {{0.3, {0.9, 0.5, 0.2, 0.0}}, {1.0, {0.9, 0.5, 0.2, 0.7}}};
    style->samplingRate = 2.0;
    scene.setVolume(0, styled(corner, style));
    for (bool jitter : {false, true}) {
        VolumeScene::set(scene.compose(), "jitter", jitter);
        VolumeScene::set(scene.compose(), "emptySpaceSkipping", false);
        const Image full = scene.render();
        const Json fullStats = scene.compose().statistics();
        VolumeScene::set(scene.compose(), "emptySpaceSkipping", true);
        const Image& skipped = scene.render();
        const Json skipStats = scene.compose().statistics();
        EXPECT_EQ(skipped.color, full.color) << "jitter " << jitter;
        EXPECT_EQ(skipped.depth, full.depth) << "jitter " << jitter;
        EXPECT_LT(skipStats["volumeSamples"].get<double>(),
                  0.25 * fullStats["volumeSamples"].get<double>());
    }

    // Clear everywhere: no non-empty brick at all; a ray takes only the partial steps that end
    // at its events, the quad and the volume's exit.
    auto clear = makeVolume({40, 40, 40}, glm::dvec3(-2.0), glm::dvec3(0.1),
                            [](int, int, int) { return 0.0f; });
    scene.setVolume(0, styled(clear, style));
    VolumeScene::set(scene.compose(), "emptySpaceSkipping", true);
    scene.render();
    const Json stats = scene.compose().statistics();
    EXPECT_GT(stats["volumeRays"].get<double>(), 0.0);
    EXPECT_LE(stats["volumeSamples"].get<double>(), 2.0 * stats["volumeRays"].get<double>());
}

TEST(VolumeJitter, SeededAndStillExactForHomogeneousMaterial) {
    VolumeScene scene(2, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    scene.setMesh(1, quadAt(1.3, kBackColor, 0.6));  // inside the slab
    scene.setVolume(
        0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, 0.7)));
    VolumeScene::set(scene.compose(), "jitter", true);
    const double sigma = extinction(kSlabAlpha, 1.0, 1.0);
    expectUniform(scene.render(),
                  exactComposite({{6.0, 14.0, sigma, kSlabColor}},
                                 {{5.0, storedFragment(kFrontColor, 0.35)},
                                  {8.7, storedFragment(kBackColor, 0.6)}},
                                 scene.background()),
                  kTolerance, "jittered slab");

    // On varying material the jitter moves the samples: the same seed gives the same image,
    // another seed another one, and both stay as close to the answer as the unjittered steps.
    const RampSlab ramp;
    scene.setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    scene.setVolume(0, ramp.volume(0.5));
    const glm::dvec4 expected = exactComposite(
        {{6.0, 14.0, ramp.opticalDepth() / 8.0, kSlabColor}},
        {{5.0, storedFragment(kFrontColor, 0.35)}, {15.0, storedFragment(kBackColor, 0.6)}},
        scene.background());
    VolumeScene::set(scene.compose(), "jitterSeed", 7);
    const Image a = scene.render();
    scene.compose().invalidate(InvalidationLevel::Output);
    EXPECT_EQ(scene.render().color, a.color);
    VolumeScene::set(scene.compose(), "jitterSeed", 8);
    const Image b = scene.render();
    EXPECT_NE(b.color, a.color);
    VolumeScene::set(scene.compose(), "jitter", false);
    const double plain = maxError(scene.render(), expected);
    EXPECT_LT(maxError(a, expected), 2 * plain);
    EXPECT_LT(maxError(b, expected), 2 * plain);
}

// ---- Bad data -------------------------------------------------------------------------------

// The slab's composite without any volume, for pixels that must show no material.
glm::dvec4 quadsOnly(const VolumeScene& scene) {
    return exactComposite(
        {}, {{5.0, storedFragment(kFrontColor, 0.35)}, {15.0, storedFragment(kBackColor, 0.6)}},
        scene.background());
}

TEST(VolumeBadData, NonFiniteVoxelsAreEmptyCountedAndWarnedOnce) {
    VolumeScene scene(2, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    scene.setMesh(0, quadAt(5.0, kFrontColor, 0.35));
    scene.setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    // x index < 4 is NaN or Inf: pixel columns 0-2 (index x 1.75, 2.25, 2.75) interpolate only
    // those, columns 5-7 (4.25 and up) only finite voxels, 3 and 4 both.
    auto v = makeVolume({8, 8, 9}, {-1.75, -1.75, -4.0}, {0.5, 0.5, 1.0}, [](int i, int j, int) {
        if (i >= 4)
            return 1.0f;
        return (i + j) % 2 ? std::numeric_limits<float>::quiet_NaN()
                           : std::numeric_limits<float>::infinity();
    });
    scene.setVolume(0, styled(v, rampStyle({0, 2}, kSlabColor, kSlabAlpha, kSlabAlpha, 2.0)));
    ScopedLogCapture log;
    const Image first = scene.render();
    Camera moved = orthoCamera();
    moved.from.y = 0.001;
    moved.to.y = 0.001;
    scene.setCamera(moved, {8, 8});
    const Image& image = scene.render();
    const glm::dvec4 slab = exactComposite(
        {{6.0, 14.0, extinction(kSlabAlpha, 1.0, referenceLength(*v)), kSlabColor}},
        {{5.0, storedFragment(kFrontColor, 0.35)}, {15.0, storedFragment(kBackColor, 0.6)}},
        scene.background());
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
            for (int k = 0; k < 4; ++k)
                ASSERT_TRUE(std::isfinite(image.at(x, y)[k])) << x << "," << y;
            if (x <= 2)
                expectPixel(image, x, y, quadsOnly(scene), kTolerance, "NaN columns");
            if (x >= 5)
                expectPixel(image, x, y, slab, kTolerance, "finite columns");
        }
    }
    // Partly NaN neighbourhoods thin the material: between the two.
    EXPECT_GT(image.at(3, 4).r, std::min(slab.r, quadsOnly(scene).r));
    EXPECT_EQ(scene.compose().statistics()["nonFiniteVoxels"], 4 * 8 * 9);
    int warnings = 0;
    for (const auto& m : log.messages()) {
        if (m.level != LogLevel::Warn)
            continue;
        ++warnings;
        EXPECT_EQ(m.text,
                  "volume 'v0.volume': 288 voxels are NaN or Inf; they are rendered as empty");
    }
    EXPECT_EQ(warnings, 1);
    (void)first;
}

TEST(VolumeBadData, VolumesThatShowNothingLeaveTheImageAsItWas) {
    VolumeScene scene(2, 1), none(2, 0);
    for (auto* s : {&scene, &none}) {
        s->setCamera(orthoCamera(), {8, 8});
        s->setMesh(0, quadAt(5.0, kFrontColor, 0.35));
        s->setMesh(1, quadAt(-5.0, kBackColor, 0.6));
    }
    const std::vector<glm::vec4> expected = none.render().color;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // All NaN; all clear; no voxels at all.
    scene.setVolume(0, styled(slabVolume(nan), rampStyle({0, 2}, kSlabColor, 0.5, 0.5, 2.0)));
    EXPECT_EQ(scene.render().color, expected) << "all NaN";
    scene.setVolume(0, styled(slabVolume(), rampStyle({0, 2}, kSlabColor, 0.0, 0.0, 2.0)));
    EXPECT_EQ(scene.render().color, expected) << "all clear";
    ScopedLogCapture log;
    auto empty = std::make_shared<Volume>();
    empty->dimensions = {0, 4, 4};
    scene.setVolume(0, empty);
    EXPECT_EQ(scene.render().color, expected) << "no voxels";
    EXPECT_EQ(scene.compose().statistics()["volumes"], 0);
    ASSERT_EQ(log.count(LogLevel::Warn), 1);
    EXPECT_EQ(log.messages()[0].text,
              "volume 'v0.volume' has no voxels (0x4x4); nothing to ray cast");
}

TEST(VolumeBadData, OneVoxelThickVolumesAreSlabsOneSpacingThick) {
    VolumeScene scene(0, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    // One slice at z = 0, spacing 0.5: t in [9.75, 10.25].
    auto slice = makeVolume({8, 8, 1}, {-1.75, -1.75, 0.0}, glm::dvec3(0.5),
                            [](int, int, int) { return 1.0f; });
    slice->style = rampStyle({0, 2}, kSlabColor, 0.3, 0.3, 2.0);
    scene.setVolume(0, slice);
    expectUniform(scene.render(),
                  exactComposite({{9.75, 10.25, extinction(0.3, 1.0, 0.5), kSlabColor}}, {},
                                 scene.background()),
                  kTolerance, "one slice");
    // One voxel at the origin, spacing 1: a unit cube, seen only where |x|, |y| < 0.5.
    auto voxel =
        makeVolume({1, 1, 1}, glm::dvec3(0.0), glm::dvec3(1.0), [](int, int, int) { return 1.0f; });
    voxel->style = rampStyle({0, 2}, kSlabColor, 0.3, 0.3, 2.0);
    scene.setVolume(0, voxel);
    const Image& image = scene.render();
    const glm::dvec4 cube = exactComposite({{9.5, 10.5, extinction(0.3, 1.0, 1.0), kSlabColor}}, {},
                                           scene.background());
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
            // Pixel centres at -0.875, -0.625, ..., 0.875.
            const bool inside = x >= 2 && x <= 5 && y >= 2 && y <= 5;
            expectPixel(image, x, y, inside ? cube : scene.background(), kTolerance, "one voxel");
        }
    }
}

TEST(VolumeBadData, TransferFunctionErrors) {
    VolumeAppearance look("look");
    Property& tf = *look.property("transferFunction");
    const std::string noPoints = [&] {
        try {
            tf.setJson(Json::parse(R"({"range": [0, 1], "points": []})"), "look.transferFunction");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    }();
    EXPECT_EQ(noPoints, "look.transferFunction: transfer function has no points");
    const std::string inverted = [&] {
        try {
            tf.setJson(Json::parse(R"({"range": [1, 0], "points": [[0, 1, 1, 1, 1]]})"),
                       "look.transferFunction");
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    }();
    EXPECT_EQ(inverted,
              "look.transferFunction: transfer function range [1, 0] is empty or inverted");

    // A style made in code is checked by the compositor.
    VolumeScene scene(0, 1);
    scene.setCamera(orthoCamera(), {4, 4});
    auto style = rampStyle({0, 2}, kSlabColor, 0.1, 0.1, 2.0);
    style->transferFunction.points.clear();
    scene.setVolume(0, styled(slabVolume(), style));
    try {
        scene.render();
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  "processor 'compose' (HybridCompositor) failed: HybridCompositor "
                  "'compose': volume 'v0.volume': transfer function has no points");
    }
}

// ---- Vector volumes, styles, caching --------------------------------------------------------

std::shared_ptr<Volume> vectorVolume() {
    auto v = std::make_shared<Volume>();
    v->dimensions = {4, 4, 9};
    v->components = 3;
    v->origin = {-1.5, -1.5, -4.0};
    v->bytes.resize(v->voxelCount() * 3 * sizeof(float));
    float* out = reinterpret_cast<float*>(v->bytes.data());
    for (int k = 0; k < 9; ++k)
        for (int j = 0; j < 4; ++j)
            for (int i = 0; i < 4; ++i) {
                *out++ = 0.1f * float(k);
                *out++ = 0.2f;
                *out++ = -0.05f * float(i + j);
            }
    v->updateStatistics();
    return v;
}

std::string renderError(VolumeScene& scene) {
    try {
        scene.render();
    } catch (const Error& e) {
        return e.what();
    }
    return "no error";
}

// Without a tile size the budget decides: STRATA_TILE_BUDGET=40K holds the 40 x 37 frame's
// targets (1480 pixels at 24 bytes) but not a whole capture (at least 52 bytes a pixel), so the
// frame is tiled, exactly; a value that is not a byte count is named.
TEST(VolumeTiles, TheBudgetTilesAFrameAndABadOneIsNamed) {
    VolumeScene scene(1, 1);
    scene.setCamera(perspective({0.5, -0.25, 12.0}, 0.1), {40, 37});
    scene.setVolume(0, centredBox(2.0));
    scene.setMesh(0, quadAt(-2.0, glm::dvec3(0.9, 0.3, 0.6), 0.4, 3.0));
    const Image plain = scene.render();
    ::setenv("STRATA_TILE_BUDGET", "40K", 1);
    scene.collect().invalidate(InvalidationLevel::Output);
    const Image tiled = scene.render();
    EXPECT_EQ(tiled.color, plain.color);
    EXPECT_EQ(scene.collect().statistics()["exactTiles"], true);
    EXPECT_GT(scene.compose().statistics()["tiles"].get<int>(), 1);
    ::setenv("STRATA_TILE_BUDGET", "lots", 1);
    scene.collect().invalidate(InvalidationLevel::Output);
    EXPECT_EQ(renderError(scene),
              "processor 'collect' (FragmentCollector) failed: FragmentCollector 'collect': "
              "STRATA_TILE_BUDGET 'lots' is not a byte count (e.g. 512M, 4G)");
    ::unsetenv("STRATA_TILE_BUDGET");
}

TEST(VolumeVectors, NeedANamedScalarAndShowIt) {
    auto vectors = vectorVolume();
    VolumeScene direct(0, 1);
    direct.setCamera(orthoCamera(), {8, 8});
    direct.setVolume(0, vectors);
    EXPECT_EQ(renderError(direct),
              "processor 'compose' (HybridCompositor) failed: HybridCompositor 'compose': volume "
              "'v0.volume' has 3 components; pick the scalar to show (VolumeAppearance scalar: "
              "magnitude, x, y or z)");

    // Through a VolumeAppearance, against scalar volumes holding the same derived values.
    VolumeScene scene(0, 0);
    Network& n = scene.network();
    auto& input = n.emplace<VolumeInput>("field");
    auto& look = n.emplace<VolumeAppearance>("look");
    n.connect("field.volume", "look.input");
    n.connect("look.output", "compose.volumes");
    scene.setCamera(orthoCamera(), {8, 8});
    input.set(vectors);
    look.property("transferFunction")
        ->setJson(
            Json::parse(
                R"({"range": [-0.5, 1], "points": [[-0.5, 0.2, 0.4, 0.9, 0.0], [1, 0.9, 0.5, 0.1, 0.3]]})"),
            "tf");
    EXPECT_EQ(
        renderError(scene),
        "processor 'look' (VolumeAppearance) failed: VolumeAppearance 'look': the volume has 3 "
        "components; pick the scalar to show (VolumeAppearance scalar: magnitude, x, y or z)");
    VolumeScene reference(0, 1);
    reference.setCamera(orthoCamera(), {8, 8});
    for (const char* scalar : {"magnitude", "x", "z"}) {
        look.property("scalar")->setJson(scalar, "scalar");
        const std::vector<glm::vec4> image = scene.render().color;
        auto style = std::make_shared<VolumeStyle>();
        style->scalar = *volumeScalarFromName(scalar);
        const std::vector<float> values = sampledScalars(*vectors, style->scalar, "test");
        auto scalarVolume = makeVolume(
            vectors->dimensions, vectors->origin, vectors->spacing,
            [&](int i, int j, int k) { return values[std::size_t((k * 4 + j) * 4 + i)]; });
        style->scalar = VolumeStyle::Scalar::Value;
        style->transferFunction = PropertyTraits<TransferFunction>::fromJson(
            look.property("transferFunction")->toJson(), "tf");
        reference.setVolume(0, styled(scalarVolume, style));
        EXPECT_EQ(reference.render().color, image) << scalar;
    }
    auto scalarVolume = slabVolume();
    input.set(scalarVolume);
    look.property("scalar")->setJson("magnitude", "scalar");
    EXPECT_EQ(
        renderError(scene),
        "processor 'look' (VolumeAppearance) failed: VolumeAppearance 'look': the volume has 1 "
        "component; scalar 'magnitude' needs a vector volume (use 'value')");
}

TEST(VolumeStyles, WithoutAStyleAWhiteRampOverTheValueRange) {
    VolumeScene scene(0, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    // Values 0 (back half) and 2 (front half): the default makes 2 opaque white.
    scene.setVolume(0, makeVolume({4, 4, 9}, {-1.5, -1.5, -4.0}, glm::dvec3(1.0),
                                  [](int, int, int k) { return k >= 4 ? 2.0f : 0.0f; }));
    expectUniform(scene.render(), {1.0, 1.0, 1.0, 1.0}, kTolerance, "default style");
    EXPECT_NEAR(scene.render().depth[0], 6.0, 1e-4);
}

TEST(VolumeStyles, TexturesAreKeptAcrossCameraMovesAndRestyling) {
    VolumeScene scene(0, 1);
    scene.setCamera(orthoCamera(), {8, 8});
    auto v = styled(slabVolume(), rampStyle({0, 2}, kSlabColor, 0.1, 0.1, 2.0));
    scene.setVolume(0, v);
    scene.render();
    EXPECT_EQ(scene.compose().statistics()["volumeUploads"], 1);
    scene.setCamera(orthoCamera(3.0), {8, 8});
    scene.render();
    EXPECT_EQ(scene.compose().statistics()["volumeUploads"], 0);
    // A copy with another style (what VolumeAppearance makes): found by its content.
    auto restyled = std::make_shared<Volume>(*v);
    restyled->style = rampStyle({0, 2}, kBoxColor, 0.2, 0.2, 4.0);
    scene.setVolume(0, restyled);
    scene.render();
    EXPECT_EQ(scene.compose().statistics()["volumeUploads"], 0);
    scene.setVolume(0, styled(slabVolume(1.5f), rampStyle({0, 2}, kSlabColor, 0.1, 0.1, 2.0)));
    scene.render();
    EXPECT_EQ(scene.compose().statistics()["volumeUploads"], 1);
}

// ---- Native voxel formats --------------------------------------------------------------------

// The float volume `f` (integer values) stored as T, as a reader of 8- and 16-bit data makes it.
template <class T>
std::shared_ptr<Volume> stored(const Volume& f, VoxelFormat format) {
    auto v = std::make_shared<Volume>(f);
    v->format = format;
    const float* from = reinterpret_cast<const float*>(f.bytes.data());
    v->bytes.resize(f.voxelCount() * sizeof(T));
    T* to = reinterpret_cast<T*>(v->bytes.data());
    for (std::size_t i = 0; i < f.voxelCount(); ++i)
        to[i] = T(from[i]);
    v->updateStatistics();
    return v;
}

// 8- and 16-bit volumes go to the GPU as 8- and 16-bit normalised textures (a quarter and a half
// of the float upload's bytes) and render the float upload's image within the filter's
// precision. The voxels are exact at their samples. llvmpipe filters R16 in float, so 16 bits
// differ by float rounding only (measured 1.8e-7); it filters R8 in fixed point, as GPUs do,
// so between samples the value is off by a fraction of the neighbours' difference, and the
// image by what the transfer function makes of that: measured 0.0033 (the styled blobs) and
// 0.021 (the white ramp, opacity rising over the whole range) on Debian 12's Mesa. The bounds
// are those figures with a quarter to spare. Shading (gradients), empty-space skipping (brick
// ranges in data units) and the default white ramp (the value range) are all exercised.
TEST(VolumeNativeVoxels, EightAndSixteenBitsRenderTheFloatImageFromFewerBytes) {
    Camera camera = perspective({1.0, 0.7, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    struct Case {
        const char* name;
        double top;  // the largest value
        VoxelFormat format;
        std::size_t bytesPerVoxel;
        double styledBound, rampBound;
    };
    for (const Case c : {Case{"uint8", 255.0, VoxelFormat::UInt8, 1, 0.0042, 0.026},
                         Case{"uint16", 4095.0, VoxelFormat::UInt16, 2, 2e-6, 2e-6}}) {
        SCOPED_TRACE(c.name);
        auto f =
            makeVolume({48, 40, 36}, glm::dvec3(-2.4), glm::dvec3(0.1), [&](int i, int j, int k) {
                const glm::dvec3 p(i, j, k);
                const auto blob = [&](glm::dvec3 m, double r) {
                    return std::exp(-glm::dot(p - m, p - m) / (r * r));
                };
                return float(std::round(
                    c.top * (0.7 * blob({14, 20, 20}, 7.0) + 0.3 * blob({34, 24, 12}, 5.0))));
            });
        for (const bool withStyle : {true, false}) {
            if (withStyle) {
                auto style = std::make_shared<VolumeStyle>();
                style->transferFunction.range = {0.0, c.top};
                style->transferFunction.points = {{0.25 * c.top, {0.9, 0.6, 0.2, 0.0}},
                                                  {c.top, {1.0, 0.9, 0.8, 0.5}}};
                style->samplingRate = 2.0;
                style->shading = true;
                f->style = style;
            } else {
                f->style = nullptr;  // the white ramp over the value range
            }
            const auto native = c.format == VoxelFormat::UInt8
                                    ? stored<std::uint8_t>(*f, c.format)
                                    : stored<std::uint16_t>(*f, c.format);
            VolumeScene scene(0, 1);
            scene.setCamera(camera, {40, 32});
            // The 32-bit upload (auto would keep these integers as 16-bit floats, exactly).
            VolumeScene::set(scene.compose(), "floatVoxels", "float32");
            scene.setVolume(0, f);
            const Image asFloat = scene.render();
            const Json floatStats = scene.compose().statistics();
            scene.setVolume(0, native);
            const Image& asStored = scene.render();
            const Json storedStats = scene.compose().statistics();
            const std::size_t voxels = f->voxelCount();
            EXPECT_EQ(floatStats["volumeTextureBytes"], 4 * voxels);
            EXPECT_EQ(storedStats["volumeTextureBytes"], c.bytesPerVoxel * voxels);
            double worst = 0.0;
            for (std::size_t i = 0; i < asFloat.color.size(); ++i) {
                for (int k = 0; k < 4; ++k) {
                    worst = std::max(worst, std::abs(double(asFloat.color[i][k]) -
                                                     double(asStored.color[i][k])));
                }
            }
            std::cout << c.name << (withStyle ? " styled" : " white ramp")
                      << ": largest difference " << worst << "\n";
            EXPECT_LT(worst, withStyle ? c.styledBound : c.rampBound) << "style " << withStyle;
            EXPECT_GT(maxError(asFloat, scene.background()), 0.05);  // the volume shows
            EXPECT_EQ(storedStats["volumeSkippedSteps"].get<double>() > 0,
                      floatStats["volumeSkippedSteps"].get<double>() > 0);
        }
    }
}

double largestDifference(const Image& a, const Image& b);

// Float volumes as 16-bit floats (the compositor's floatVoxels). auto keeps a volume whose every
// value is a 16-bit float exactly (integers up to 2048 here, and NaN voxels beside them, with
// the validity channel) in 2 bytes a voxel (4 with validity), and llvmpipe filters the texels
// in float, so the image is the 32-bit upload's bit for bit. float16 rounds every value of a
// smooth volume to 11 significant bits (a relative error of at most 2^-12): measured 1.2e-4 on
// these blobs, styled and shaded; the bound is 5e-4. A value beyond 65504 is refused.
TEST(VolumeFloatVoxels, SixteenBitsWhereTheValuesAllowOrWhenAsked) {
    Camera camera = perspective({1.0, 0.7, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    const auto blobs = [](double top, bool integers) {
        return makeVolume(
            {48, 40, 36}, glm::dvec3(-2.4), glm::dvec3(0.1), [=](int i, int j, int k) {
                const glm::dvec3 p(i, j, k);
                const auto blob = [&](glm::dvec3 m, double r) {
                    return std::exp(-glm::dot(p - m, p - m) / (r * r));
                };
                const double v =
                    top * (0.7 * blob({14, 20, 20}, 7.0) + 0.3 * blob({34, 24, 12}, 5.0));
                return float(integers ? std::round(v) : v);
            });
    };
    const auto styledWith = [](std::shared_ptr<Volume> v, double top) {
        auto style = std::make_shared<VolumeStyle>();
        style->transferFunction.range = {0.0, top};
        style->transferFunction.points = {{0.25 * top, {0.9, 0.6, 0.2, 0.0}},
                                          {top, {1.0, 0.9, 0.8, 0.5}}};
        style->samplingRate = 2.0;
        style->shading = true;
        v->style = style;
        return v;
    };
    VolumeScene scene(0, 1);
    scene.setCamera(camera, {40, 32});
    const auto render = [&](const char* mode, std::shared_ptr<Volume> v) {
        VolumeScene::set(scene.compose(), "floatVoxels", mode);
        scene.setVolume(0, std::move(v));
        Image image = scene.render();
        return std::make_pair(image, scene.compose().statistics());
    };

    auto integers = styledWith(blobs(2000.0, true), 2000.0);
    const std::size_t voxels = integers->voxelCount();
    const auto [exact, exactStats] = render("float32", integers);
    EXPECT_EQ(exactStats["volumeTextureBytes"], 4 * voxels);
    EXPECT_EQ(exactStats["volumeHalfFloatBricks"], 0);
    const auto [half, halfStats] = render("auto", integers);
    EXPECT_EQ(halfStats["volumeTextureBytes"], 2 * voxels);
    EXPECT_EQ(halfStats["volumeHalfFloatBricks"], 1);
    EXPECT_EQ(half.color, exact.color);
    EXPECT_GT(maxError(exact, scene.background()), 0.05);  // the volume shows

    // NaN voxels: the validity channel comes along, still exact.
    auto holes = std::make_shared<Volume>(*integers);
    float* values = reinterpret_cast<float*>(holes->bytes.data());
    for (std::size_t i = 0; i < voxels; i += 97)
        values[i] = std::numeric_limits<float>::quiet_NaN();
    holes->updateStatistics();
    const auto [holesExact, holesExactStats] = render("float32", holes);
    const auto [holesHalf, holesHalfStats] = render("auto", holes);
    EXPECT_EQ(holesExactStats["volumeTextureBytes"], 8 * voxels);
    EXPECT_EQ(holesHalfStats["volumeTextureBytes"], 4 * voxels);
    EXPECT_EQ(holesHalf.color, holesExact.color);

    // A smooth volume: auto keeps 32 bits, float16 rounds.
    auto smooth = styledWith(blobs(1.0, false), 1.0);
    const auto [full, fullStats] = render("auto", smooth);
    EXPECT_EQ(fullStats["volumeHalfFloatBricks"], 0);
    const auto [rounded, roundedStats] = render("float16", smooth);
    EXPECT_EQ(roundedStats["volumeTextureBytes"], 2 * voxels);
    const double worst = largestDifference(full, rounded);
    std::cout << "float16: largest difference " << worst << "\n";
    EXPECT_GT(worst, 0.0);
    EXPECT_LT(worst, 5e-4);

    auto huge = styledWith(blobs(1e5, false), 1e5);
    VolumeScene::set(scene.compose(), "floatVoxels", "float16");
    scene.setVolume(0, huge);
    const std::string error = renderError(scene);
    EXPECT_NE(error.find("HybridCompositor 'compose': volume 'v0.volume': floatVoxels float16 "
                         "cannot hold the value "),
              std::string::npos)
        << error;
    EXPECT_NE(error.find("(16-bit floats end at 65504); use auto or float32"), std::string::npos)
        << error;
}

// ---- Bricks ----------------------------------------------------------------------------------

// The voxels x0 .. x1 (inclusive) of `v`, as a volume of their own in the same place.
std::shared_ptr<Volume> slabOf(const Volume& v, int x0, int x1) {
    const float* all = reinterpret_cast<const float*>(v.bytes.data());
    auto part = makeVolume({x1 - x0 + 1, v.dimensions.y, v.dimensions.z},
                           v.origin + glm::dvec3(x0 * v.spacing.x, 0.0, 0.0), v.spacing,
                           [&](int i, int j, int k) {
                               return all[(std::size_t(k) * v.dimensions.y + j) * v.dimensions.x +
                                          std::size_t(i + x0)];
                           });
    part->style = v.style;
    return part;
}

double largestDifference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.color.size(); ++i)
        for (int k = 0; k < 4; ++k)
            worst = std::max(worst, std::abs(double(a.color[i][k]) - double(b.color[i][k])));
    return worst;
}

std::shared_ptr<Volume> brickTestVolume(glm::ivec3 dims, glm::dvec3 spacing, bool shading) {
    auto v = makeVolume(dims, glm::dvec3(-2.4, -2.0, -1.8), spacing, [&](int i, int j, int k) {
        const glm::dvec3 p = glm::dvec3(i, j, k) / glm::dvec3(dims - 1);
        return float(std::exp(-8.0 * glm::dot(p - 0.45, p - 0.45)) + 0.3 * p.x);
    });
    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction.range = {0.0, 1.3};
    style->transferFunction.points = {{0.3, {0.9, 0.6, 0.2, 0.0}}, {1.3, {1.0, 0.9, 0.8, 0.4}}};
    style->samplingRate = 2.0;
    style->shading = shading;
    return styled(v, style);
}

// A volume over the brick budget is cast as bricks: here two, boxes sharing the plane x = 23.
// The bricks share the whole volume's events, and a step samples the brick its midpoint is in,
// with ghost voxels keeping interpolation and gradients at the plane what the whole volume
// gives: the image is the unsplit one up to float rounding of the texture coordinates
// (measured 4.2e-7 without shading, 3.6e-7 with). The two halves cast as two volumes by hand
// differ by more, since their entries and exits split the steps at the plane (1.3e-5 without
// shading; with shading their gradients at the plane are one-sided, 0.0042).
TEST(VolumeBricks, TwoBricksAreTheTwoHalvesCastTogether) {
    Camera camera = perspective({1.0, 0.7, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    for (const bool shading : {false, true}) {
        SCOPED_TRACE(shading ? "shading" : "no shading");
        const auto whole = brickTestVolume({48, 40, 36}, glm::dvec3(0.1), shading);
        VolumeScene scene(0, 1);
        scene.setCamera(camera, {40, 32});
        scene.setVolume(0, whole);
        const Image unsplit = scene.render();
        EXPECT_EQ(scene.compose().statistics()["volumeBricks"], 1);
        // 48 x 40 x 36 floats are 0.26 MiB; two bricks of 26 and 27 voxels along x fit 0.2.
        VolumeScene::set(scene.compose(), "brickMegabytes", 0.2);
        const Image bricked = scene.render();
        const Json stats = scene.compose().statistics();
        EXPECT_EQ(stats["volumes"], 1);
        EXPECT_EQ(stats["volumeBricks"], 2);
        EXPECT_EQ(stats["volumeTextureBytes"], (26 + 27) * 40 * 36 * 4);
        // STRATA_BRICK_BUDGET lowers the property's budget the same way, and names a bad value.
        VolumeScene::set(scene.compose(), "brickMegabytes", 2048.0);
        ::setenv("STRATA_BRICK_BUDGET", "200K", 1);
        EXPECT_EQ(largestDifference(scene.render(), bricked), 0.0);
        EXPECT_EQ(scene.compose().statistics()["volumeBricks"], 2);
        ::setenv("STRATA_BRICK_BUDGET", "lots", 1);
        // (read when the compositor runs: a property change makes it run again)
        VolumeScene::set(scene.compose(), "brickMegabytes", 1024.0);
        EXPECT_EQ(renderError(scene),
                  "processor 'compose' (HybridCompositor) failed: HybridCompositor 'compose': "
                  "STRATA_BRICK_BUDGET 'lots' is not a byte count (e.g. 512M, 4G)");
        ::unsetenv("STRATA_BRICK_BUDGET");
        VolumeScene two(0, 2);
        two.setCamera(camera, {40, 32});
        two.setVolume(0, slabOf(*whole, 0, 23));
        two.setVolume(1, slabOf(*whole, 23, 47));
        const Image halves = two.render();
        const double toHalves = largestDifference(bricked, halves);
        const double toUnsplit = largestDifference(bricked, unsplit);
        std::cout << (shading ? "shading" : "no shading") << ": bricks vs halves " << toHalves
                  << ", bricks vs the unsplit volume " << toUnsplit << "\n";
        EXPECT_LT(toUnsplit, 1e-5);
        if (!shading) {
            EXPECT_LT(toHalves, 5e-5);
        }
        EXPECT_GT(maxError(unsplit, scene.background()), 0.05);
    }
}

// A brick whose values all map to opacity 0 under the volume's transfer function is never
// uploaded, and the image is the unsplit volume's (empty space needs no texture).
TEST(VolumeBricks, ClearBricksAreNotUploaded) {
    Camera camera = perspective({1.0, 0.7, 7.0}, 0.1);
    camera.to = glm::dvec3(0.0);
    // Material only where x > 30 of 48; the map is clear below 0.3.
    auto v = makeVolume({48, 40, 36}, glm::dvec3(-2.4, -2.0, -1.8), glm::dvec3(0.1),
                        [](int i, int j, int k) {
                            if (i <= 30)
                                return 0.0f;
                            const glm::dvec3 p(i - 40, j - 20, k - 18);
                            return float(std::exp(-glm::dot(p, p) / 40.0));
                        });
    v->style = brickTestVolume({2, 2, 2}, glm::dvec3(1.0), true)->style;
    VolumeScene scene(0, 1);
    scene.setCamera(camera, {40, 32});
    scene.setVolume(0, v);
    const Image unsplit = scene.render();
    VolumeScene::set(scene.compose(), "brickMegabytes", 0.2);
    const Image bricked = scene.render();
    const Json stats = scene.compose().statistics();
    EXPECT_EQ(stats["volumes"], 1);
    EXPECT_EQ(stats["volumeBricks"], 1);
    EXPECT_EQ(stats["volumeClearBricks"], 1);
    EXPECT_EQ(stats["volumeTextureBytes"], 27 * 40 * 36 * 4);
    EXPECT_LT(largestDifference(bricked, unsplit), 1e-5);
    EXPECT_GT(maxError(unsplit, scene.background()), 0.05);
}

// A volume longer than the GPU's largest 3D texture (2048 on llvmpipe) renders, as bricks, and
// is the two halves cast as two volumes; before bricks it could not be uploaded at all.
TEST(VolumeBricks, LongerThanTheLargestTextureRendersAsBricks) {
    VolumeScene scene(0, 1);
    scene.setCamera(orthoCamera(), {24, 8});
    gl::Context::shared();  // for the limit
    const int longest = gl::max3DTextureSize() + 10;
    const double spacing = 4.0 / (longest - 1);
    auto v = brickTestVolume({longest, 3, 3}, {spacing, 1.0, 1.0}, false);
    v->origin = glm::dvec3(-2.0, -1.0, -1.0);
    scene.setVolume(0, v);
    const Image bricked = scene.render();
    EXPECT_EQ(scene.compose().statistics()["volumeBricks"], 2);
    const int middle = (longest - 1) / 2;
    VolumeScene two(0, 2);
    two.setCamera(orthoCamera(), {24, 8});
    two.setVolume(0, slabOf(*v, 0, middle));
    two.setVolume(1, slabOf(*v, middle, longest - 1));
    const Image halves = two.render();
    EXPECT_LT(largestDifference(bricked, halves), 1e-5);
    EXPECT_GT(maxError(bricked, scene.background()), 0.05);
    // A budget no eight bricks can meet is refused, naming the volume and the property.
    VolumeScene::set(scene.compose(), "brickMegabytes", 0.001);
    EXPECT_EQ(renderError(scene),
              "processor 'compose' (HybridCompositor) failed: HybridCompositor 'compose': "
              "volume 'v0.volume': cannot split the volume into "
              "bricks of at most " +
                  std::to_string(gl::max3DTextureSize()) +
                  " voxels per axis and 0.001 MiB (at most 8 bricks and volumes are cast "
                  "together; raise brickMegabytes)");
}

TEST(VolumeStyles, AtMostEightVolumes) {
    VolumeScene scene(0, 9);
    scene.setCamera(orthoCamera(), {4, 4});
    for (int i = 0; i < 9; ++i)
        scene.setVolume(i,
                        styled(slabVolume(float(i)), rampStyle({0, 9}, kSlabColor, 0.1, 0.1, 1.0)));
    EXPECT_EQ(renderError(scene),
              "processor 'compose' (HybridCompositor) failed: HybridCompositor "
              "'compose': 9 volumes connected, at most 8 are cast together");
}

}  // namespace
}  // namespace strata
