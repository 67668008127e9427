// Gradient-shaded volumes against a double-precision reference, at arbitrary angles and with
// the shipped scenes' kinds of transfer function (issue 30): the heart's five points (colour and
// opacity ramps that meet at kinks) and the protein's named diverging map with its six opacity
// points.
//
// The scene: an oblique grid (rotated, sheared, anisotropic spacing) holding a field that is
// linear in world space, v(p) = v0 + g . (p - centre), seen by a perspective camera from a side,
// so the gradient meets the view rays at angles from about 30 to 90 degrees (N.V from 0.88 down
// to 0, where the two-sided shading turns the normal round). Trilinear
// interpolation reproduces a linear field, so the value at every sample is known in closed form;
// so is the central difference the ray caster takes, including where a neighbour lies outside
// the grid and the texture's edge clamp holds the boundary value (within one voxel of a face).
//
// The reference integrates emission-absorption along each pixel's exact ray in double
// precision: 8000 steps across the volume (16000 change no error below by more than 1e-6), each
// with its opacity corrected exactly, the transfer function evaluated as the continuous
// piecewise-linear function its points define (TransferFunction::sample), and Blinn-Phong with the
// headlight at the eye (the constants of glsl/mesh/shading_constants.h). The ray caster's midpoint
// rule is second order in its step, so the test checks the order of convergence over sampling rates
// 1 to 16, and the error at the finest rate against a bound set from measurement (stated below). At
// rate 32 the error falls to 6e-6 (heart) and 3e-5 (protein): what is left is float rounding,
// nothing systematic.

#include <gtest/gtest.h>

#include <cmath>

#include "data/color_maps.h"
#include "render/volume_raycaster.h"
#include "volume_fixture.h"

namespace strata {
namespace {

using namespace test;

// The volume and its linear field.
struct LinearField {
    std::shared_ptr<Volume> volume;
    glm::dmat4 worldToIndex;
    glm::dvec3 centre;    // world
    glm::dvec3 gradient;  // world, per world unit
    double v0 = 0.0;

    double valueAtIndex(const glm::dvec3& index) const {
        const glm::dvec3 p(volume->indexToWorld() * glm::dvec4(index, 1.0));
        return v0 + glm::dot(gradient, p - centre);
    }
    // The ray caster's gradient (glsl/raycast/volumes.glsl, shadeSample): central differences
    // of one voxel in index space, each neighbour clamped to the grid as the texture's edge
    // clamp holds it, then taken to world space by the transposed world -> index matrix.
    glm::dvec3 shaderGradient(const glm::dvec3& index) const {
        glm::dvec3 g;
        for (int a = 0; a < 3; ++a) {
            glm::dvec3 up = index, down = index;
            const double last = volume->dimensions[a] - 1.0;
            up[a] = std::clamp(index[a] + 1.0, 0.0, last);
            down[a] = std::clamp(index[a] - 1.0, 0.0, last);
            g[a] = 0.5 * (valueAtIndex(up) - valueAtIndex(down));
        }
        return glm::transpose(glm::dmat3(worldToIndex)) * g;
    }
};

// 12 x 10 x 14 voxels of spacing (0.5, 0.6, 0.55) on a rotated, sheared grid; the field's
// direction is fixed and its strength chosen so that it spans [v0 - amplitude, v0 + amplitude]
// over the grid's corners.
LinearField obliqueField(double v0, double amplitude) {
    LinearField f;
    auto v = std::make_shared<Volume>();
    v->dimensions = {12, 10, 14};
    v->origin = {-2.6, -3.1, -3.4};
    v->spacing = {0.5, 0.6, 0.55};
    const double c = std::cos(0.5), s = std::sin(0.5);
    v->orientation = glm::dmat3(glm::dvec3(c, s, 0.0), glm::normalize(glm::dvec3(-s, c, 0.25)),
                                glm::normalize(glm::dvec3(0.15, -0.2, 1.0)));
    f.volume = v;
    f.worldToIndex = glm::inverse(v->indexToWorld());
    const glm::dvec3 last = glm::dvec3(v->dimensions) - 1.0;
    f.centre = glm::dvec3(v->indexToWorld() * glm::dvec4(0.5 * last, 1.0));
    const glm::dvec3 direction = glm::normalize(glm::dvec3(1.0, 0.1, 0.5));
    double reach = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 index(corner & 1 ? last.x : 0.0, corner & 2 ? last.y : 0.0,
                               corner & 4 ? last.z : 0.0);
        const glm::dvec3 p(v->indexToWorld() * glm::dvec4(index, 1.0));
        reach = std::max(reach, std::abs(glm::dot(direction, p - f.centre)));
    }
    f.gradient = direction * (amplitude / reach);
    f.v0 = v0;
    v->bytes.resize(v->voxelCount() * sizeof(float));
    float* out = reinterpret_cast<float*>(v->bytes.data());
    for (int k = 0; k < v->dimensions.z; ++k)
        for (int j = 0; j < v->dimensions.y; ++j)
            for (int i = 0; i < v->dimensions.x; ++i)
                *out++ = static_cast<float>(f.valueAtIndex(glm::dvec3(i, j, k)));
    v->updateStatistics();
    return f;
}

// The headlight (glsl/mesh/shading.glsl) in double: two-sided, light and half vector at the eye.
glm::dvec3 headlight(const glm::dvec3& color, const glm::dvec3& normal, const glm::dvec3& toEye) {
    const double facing = std::abs(glm::dot(glm::normalize(normal), glm::normalize(toEye)));
    return color * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * facing) +
           glm::dvec3(STRATA_SHADING_SPECULAR * std::pow(facing, STRATA_SHADING_SHININESS));
}

// Where the shading's angle ranged over the reference's samples that carry colour.
struct Facing {
    double lowest = 1.0, highest = 0.0;
};

// The pixel's colour over the premultiplied background, in double. `shaded` false gives what an
// unshaded (or an always eye-facing) ray caster would show, for the test's own negative check.
glm::dvec4 referencePixel(const LinearField& f, const VolumeStyle& style, const Ray& ray,
                          const glm::dvec4& background, bool shaded, Facing* facing) {
    glm::dvec2 span = volumeSpan(*f.volume, ray);
    span.x = std::max(span.x, ray.tNear);
    glm::dvec4 sum(0.0);
    if (span.x < span.y) {
        const glm::dmat4& toIndex = f.worldToIndex;
        const double h = referenceLength(*f.volume);
        const int steps = 8000;
        const double ds = (span.y - span.x) / steps;
        for (int n = 0; n < steps; ++n) {
            const double t = span.x + (n + 0.5) * ds;
            const glm::dvec3 p = ray.origin + t * ray.dir;
            const glm::dvec3 index(toIndex * glm::dvec4(p, 1.0));
            const glm::dvec4 c = style.transferFunction.sample(f.valueAtIndex(index));
            if (c.a <= 0.0)
                continue;
            const double sigma = -std::log1p(-c.a) * style.opacityScale / h;
            const double a = -std::expm1(-sigma * ds);
            glm::dvec3 rgb(c);
            if (shaded) {
                const glm::dvec3 normal = f.shaderGradient(index);
                const glm::dvec3 toEye = -ray.dir;  // perspective: the eye is the ray's origin
                rgb = headlight(rgb, normal, toEye);
                if (facing) {
                    const double k = std::abs(glm::dot(glm::normalize(normal), toEye));
                    facing->lowest = std::min(facing->lowest, k);
                    facing->highest = std::max(facing->highest, k);
                }
            }
            const double w = (1.0 - sum.a) * a;
            sum += glm::dvec4(w * rgb, w);
        }
    }
    return sum + (1.0 - sum.a) * background;
}

double maxPixelError(const Image& image, const std::vector<glm::dvec4>& expected) {
    double e = 0.0;
    for (std::size_t i = 0; i < expected.size(); ++i)
        for (int k = 0; k < 4; ++k)
            e = std::max(e, std::abs(double(image.color[i][k]) - expected[i][k]));
    return e;
}

Camera sideCamera() {
    Camera c;
    c.from = {-9.0, -7.5, 6.0};
    c.to = {0.3, -0.2, 0.1};
    c.up = {0.0, 0.0, 1.0};
    c.fovY = 50.0;
    c.nearPlane = 0.1;
    c.farPlane = 100.0;
    return c;
}

struct Measured {
    std::vector<double> errors;  // max over pixels, per sampling rate
    double unshadedError = 0.0;  // the unshaded reference against the finest image
    Facing facing;
    int inside = 0;  // pixels whose ray meets the volume
};

Measured measure(const LinearField& field, VolumeStyle style, const std::vector<double>& rates) {
    const Camera camera = sideCamera();
    const glm::ivec2 size(24, 18);
    VolumeScene scene(0, 1);
    scene.setCamera(camera, size);
    style.shading = true;
    Measured m;
    std::vector<glm::dvec4> expected, unshaded;
    for (int y = 0; y < size.y; ++y) {
        for (int x = 0; x < size.x; ++x) {
            const Ray ray = pixelRay(camera, size, x, y);
            const glm::dvec2 span = volumeSpan(*field.volume, ray);
            m.inside += span.x < span.y ? 1 : 0;
            expected.push_back(
                referencePixel(field, style, ray, scene.background(), true, &m.facing));
            unshaded.push_back(
                referencePixel(field, style, ray, scene.background(), false, nullptr));
        }
    }
    for (double rate : rates) {
        style.samplingRate = rate;
        auto volume = std::make_shared<Volume>(*field.volume);
        volume->style = std::make_shared<VolumeStyle>(style);
        scene.setVolume(0, volume);
        const Image& image = scene.render();
        m.errors.push_back(maxPixelError(image, expected));
        if (rate == rates.back())
            m.unshadedError = maxPixelError(image, unshaded);
    }
    return m;
}

void report(const char* what, const Measured& m, const std::vector<double>& rates) {
    std::string line = std::string(what) + ": max error";
    for (std::size_t i = 0; i < rates.size(); ++i)
        line += " " + std::to_string(m.errors[i]) + " (rate " + std::to_string(rates[i]) + ")";
    line += "; unshaded reference off by " + std::to_string(m.unshadedError) + "; N.V in [" +
            std::to_string(m.facing.lowest) + ", " + std::to_string(m.facing.highest) + "]";
    std::printf("%s\n", line.c_str());
}

const std::vector<double> kRates = {1.0, 2.0, 4.0, 8.0, 16.0};

// The order of convergence over kRates: the step is 1 / rate reference lengths.
double orderOverRates(const std::vector<double>& errors) {
    std::vector<double> steps;
    for (double rate : kRates)
        steps.push_back(1.0 / rate);
    return observedOrder(steps, errors);
}

// The heart's vessel transfer function (workspaces/heart.json, "vesselLook"): clear to 0.55,
// then colour and opacity ramps with kinks at 0.7 and 0.85. The field spans [0.05, 0.85] so
// the densest material (opacity 0.8 per reference length) is reached but never 1.
TEST(VolumeShading, HeartTransferFunctionAtObliqueAnglesMatchesTheDoubleReference) {
    const LinearField field = obliqueField(0.45, 0.4);
    VolumeStyle style;
    style.transferFunction.range = {0.0, 1.0};
    style.transferFunction.points = {{0.0, {1.0, 1.0, 1.0, 0.0}},
                                     {0.55, {1.0, 0.9, 0.5, 0.0}},
                                     {0.7, {1.0, 0.95, 0.6, 0.3}},
                                     {0.85, {1.0, 1.0, 0.8, 0.8}},
                                     {1.0, {1.0, 1.0, 0.95, 1.0}}};
    const Measured m = measure(field, style, kRates);
    report("heart", m, kRates);
    EXPECT_GT(m.inside, 150);  // of 432
    // The angles are arbitrary: the gradient faces the eye nowhere near everywhere (measured
    // N.V from 0.10 to 0.88).
    EXPECT_LT(m.facing.lowest, 0.3);
    EXPECT_GT(m.facing.highest, 0.8);
    // Second order (measured 1.82): the midpoint rule; the transfer function's kinks, the
    // gradient's at one voxel from a face and the table's linear filtering between its 1024
    // entries add no first-order term.
    EXPECT_GT(orderOverRates(m.errors), 1.6);
    // Measured 2.7e-3 at rate 1, 5.3e-5 at rate 8 and 1.4e-5 at rate 16 (24 x 18 pixels); the
    // bound leaves a factor of about 3.
    EXPECT_LT(m.errors.back(), 4e-5);
    // Shading with the eye-facing normal instead is off by 0.31: the check sees the angle.
    EXPECT_GT(m.unshadedError, 0.05);
}

// The protein's potential (workspaces/protein.json, "potentialLook"): the electrostatics map
// (33 colour samples) over [-3, 3], opacity from six points, clear in [-0.6, 0.6]. The field
// spans [-3.3, 3.3], beyond the range at both ends, where the end colours hold.
TEST(VolumeShading, ProteinColourMapAtObliqueAnglesMatchesTheDoubleReference) {
    const LinearField field = obliqueField(0.0, 3.3);
    VolumeStyle style;
    style.transferFunction = colorMapTransferFunction(
        "electrostatics", {-3.0, 3.0},
        {{-3.0, 0.15}, {-1.2, 0.04}, {-0.6, 0.0}, {0.6, 0.0}, {1.2, 0.04}, {3.0, 0.15}});
    // Its opacities (at most 0.15 per reference length) would leave these 14-voxel rays almost
    // clear; the protein's rays cross over 60 voxels.
    style.opacityScale = 4.0;
    const Measured m = measure(field, style, kRates);
    report("protein", m, kRates);
    EXPECT_GT(m.inside, 150);
    EXPECT_LT(m.facing.lowest, 0.3);  // measured 0.0 to 0.88
    EXPECT_GT(m.facing.highest, 0.8);
    EXPECT_GT(orderOverRates(m.errors), 1.6);  // measured 1.84
    // Measured 3.4e-2 at rate 1, 5.5e-4 at rate 8 and 1.4e-4 at rate 16: the map's 33 samples
    // are 32 more kinks than the heart's, and the opacity is four times as dense.
    EXPECT_LT(m.errors.back(), 4e-4);
    EXPECT_GT(m.unshadedError, 0.05);  // measured 0.67
}

}  // namespace
}  // namespace strata
