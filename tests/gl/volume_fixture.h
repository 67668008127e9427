#pragma once
// Helpers for volume rendering tests and benchmarks: volumes made in code, a scene network
// (meshes and volumes -> FragmentCollector -> HybridCompositor -> capture), and the exact
// emission-absorption answer along a ray in double precision.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "algorithm/reference_compositor.h"
#include "glsl/mesh/shading_constants.h"
#include "ports/volume_port.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"
#include "render_fixture.h"

namespace strata::test {

// A float volume with `value(i, j, k)` per voxel; world = origin + index * spacing.
inline std::shared_ptr<Volume> makeVolume(glm::ivec3 dims, glm::dvec3 origin, glm::dvec3 spacing,
                                          const std::function<float(int, int, int)>& value) {
    auto v = std::make_shared<Volume>();
    v->dimensions = dims;
    v->origin = origin;
    v->spacing = spacing;
    v->bytes.resize(v->voxelCount() * sizeof(float));
    float* out = reinterpret_cast<float*>(v->bytes.data());
    for (int k = 0; k < dims.z; ++k)
        for (int j = 0; j < dims.y; ++j)
            for (int i = 0; i < dims.x; ++i)
                *out++ = value(i, j, k);
    v->updateStatistics();
    return v;
}

// A float volume of `components` per voxel at unit spacing: f(voxel, out) writes one voxel's
// components (vector fields, noise).
inline std::shared_ptr<Volume> makeFieldVolume(glm::ivec3 dims, int components,
                                               const std::function<void(glm::ivec3, float*)>& f) {
    auto v = std::make_shared<Volume>();
    v->dimensions = dims;
    v->components = components;
    v->fieldName = "generated";
    v->bytes.resize(v->voxelCount() * static_cast<std::size_t>(components) * sizeof(float));
    float* out = reinterpret_cast<float*>(v->bytes.data());
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x, out += components)
                f({x, y, z}, out);
    v->updateStatistics();
    return v;
}

// A style whose transfer function is linear from (range.x: c, alphaLow) to (range.y: c, alphaHigh).
inline std::shared_ptr<VolumeStyle> rampStyle(glm::dvec2 range, glm::dvec3 color, double alphaLow,
                                              double alphaHigh, double samplingRate,
                                              double opacityScale = 1.0) {
    auto s = std::make_shared<VolumeStyle>();
    s->transferFunction.range = range;
    s->transferFunction.points = {{range.x, glm::dvec4(color, alphaLow)},
                                  {range.y, glm::dvec4(color, alphaHigh)}};
    s->samplingRate = samplingRate;
    s->opacityScale = opacityScale;
    return s;
}

inline std::shared_ptr<Volume> styled(std::shared_ptr<Volume> v, std::shared_ptr<VolumeStyle> s) {
    v->style = std::move(s);
    return v;
}

// A square quad of half size `half` in the plane z, facing +z, colour per vertex.
inline std::shared_ptr<Mesh> quadAt(double z, glm::dvec3 color, double opacity,
                                    double half = 50.0) {
    auto mesh = quad(half, z, glm::vec3(color));
    mesh->opacity = static_cast<float>(opacity);
    return mesh;
}

// The colour the capture stores for a surface seen at N.V = `facing` (headlight shading,
// clamped and quantised to 8 bits like the A-buffer), straight alpha.
inline glm::dvec4 storedFragment(glm::dvec3 color, double opacity, double facing = 1.0) {
    const glm::dvec3 shaded =
        color * (STRATA_SHADING_AMBIENT + STRATA_SHADING_DIFFUSE * facing) +
        glm::dvec3(STRATA_SHADING_SPECULAR * std::pow(facing, STRATA_SHADING_SHININESS));
    return quantizeUnorm8(glm::dvec4(glm::clamp(shaded, 0.0, 1.0), opacity));
}

// Homogeneous material on [t0, t1] of a ray: extinction per world unit and straight colour.
struct Medium {
    double t0, t1;
    double sigma;
    glm::dvec3 color;
};
// A fragment at depth t (straight colour, opacity).
struct Layer {
    double t;
    glm::dvec4 color;
};

// Extinction of material whose transfer-function opacity per reference length h is `alpha`.
inline double extinction(double alpha, double opacityScale, double h) {
    return -std::log1p(-alpha) * opacityScale / h;
}

// Front-to-back emission-absorption along one ray, exact for homogeneous media that may
// overlap (their extinctions add, their colours mix by extinction), with fragments in between,
// then the premultiplied background.
inline glm::dvec4 exactComposite(const std::vector<Medium>& media, std::vector<Layer> layers,
                                 const glm::dvec4& background) {
    std::vector<double> cuts;
    for (const auto& m : media) {
        if (m.t1 > m.t0) {
            cuts.push_back(m.t0);
            cuts.push_back(m.t1);
        }
    }
    for (const auto& l : layers)
        cuts.push_back(l.t);
    std::sort(cuts.begin(), cuts.end());
    cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    std::sort(layers.begin(), layers.end(),
              [](const Layer& a, const Layer& b) { return a.t < b.t; });
    glm::dvec4 sum(0.0);
    std::size_t next = 0;
    auto add = [&](const glm::dvec3& c, double a) {
        const double w = (1.0 - sum.a) * a;
        sum += glm::dvec4(w * c, w);
    };
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
        const double a = cuts[i], b = cuts[i + 1];
        while (next < layers.size() && layers[next].t <= a) {
            add(glm::dvec3(layers[next].color), layers[next].color.a);
            ++next;
        }
        double sigma = 0.0;
        glm::dvec3 emission(0.0);
        for (const auto& m : media) {
            if (m.t0 <= a && b <= m.t1) {
                sigma += m.sigma;
                emission += m.sigma * m.color;
            }
        }
        if (sigma > 0.0)
            add(emission / sigma, -std::expm1(-sigma * (b - a)));
    }
    for (; next < layers.size(); ++next)
        add(glm::dvec3(layers[next].color), layers[next].color.a);
    return sum + (1.0 - sum.a) * background;
}

// meshes and volumes -> collect -> compose -> capture, rendered on demand.
class VolumeScene {
public:
    VolumeScene(int meshes, int volumes) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        capture_ = &network_.emplace<ImageCapture>("capture");
        network_.connect("collect.fragments", "compose.fragments");
        network_.connect("compose.image", "capture.image");
        for (int i = 0; i < meshes; ++i) {
            auto& m = network_.emplace<MeshInput>("m" + std::to_string(i));
            network_.connect(m.outport("mesh")->path(), "collect.meshes");
            meshes_.push_back(&m);
            m.set(quadAt(0.0, glm::dvec3(0.0), 0.0));
        }
        for (int i = 0; i < volumes; ++i) {
            auto& v = network_.emplace<VolumeInput>("v" + std::to_string(i));
            network_.connect(v.outport("volume")->path(), "compose.volumes");
            volumes_.push_back(&v);
        }
        set(*compose_, "terminationOpacity", 1.0);
        set(*compose_, "background", Json::array({0.05, 0.1, 0.15, 1.0}));
    }

    glm::dvec4 background() const { return {0.05, 0.1, 0.15, 1.0}; }
    void setMesh(int i, std::shared_ptr<const Mesh> mesh) {
        meshes_[std::size_t(i)]->set(std::move(mesh));
    }
    void setVolume(int i, std::shared_ptr<const Volume> v) {
        volumes_[std::size_t(i)]->set(std::move(v));
    }
    void setCamera(const Camera& camera, glm::ivec2 size) {
        collect_->camera().set(camera);
        collect_->size().set(size);
    }
    const Image& render() {
        network_.compile().run();
        return *capture_->image;
    }
    FragmentCollector& collect() { return *collect_; }
    HybridCompositor& compose() { return *compose_; }
    Network& network() { return network_; }

    static void set(Processor& p, const char* name, const Json& value) {
        p.property(name)->setJson(value, name);
    }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    ImageCapture* capture_;
    std::vector<MeshInput*> meshes_;
    std::vector<VolumeInput*> volumes_;
};

// An orthographic camera on the z axis at z = 10 looking down -z; ray depth t = 10 - z.
inline Camera orthoCamera(double height = 2.0) {
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.from = {0.0, 0.0, 10.0};
    c.to = {0.0, 0.0, 0.0};
    c.height = height;
    c.nearPlane = 0.1;
    c.farPlane = 100.0;
    return c;
}

// The ray through pixel (x, y) (Image rows: 0 is the top), as the resolve pass builds it.
struct Ray {
    glm::dvec3 origin, dir;
    double tNear, tFar;
};
inline Ray pixelRay(const Camera& c, glm::ivec2 size, int x, int yImage) {
    const int yGl = size.y - 1 - yImage;
    const glm::dvec2 ndc((x + 0.5) / size.x * 2.0 - 1.0, (yGl + 0.5) / size.y * 2.0 - 1.0);
    const glm::dvec3 f = c.direction();
    const glm::dvec3 r = glm::normalize(glm::cross(f, c.up));
    const glm::dvec3 u = glm::cross(r, f);
    const double aspect = double(size.x) / size.y;
    Ray ray;
    if (c.projection == Camera::Projection::Orthographic) {
        const double h = c.height / 2.0;
        ray.origin = c.from + ndc.x * h * aspect * r + ndc.y * h * u;
        ray.dir = f;
        ray.tNear = c.nearPlane;
        ray.tFar = c.farPlane;
    } else {
        const double h = std::tan(glm::radians(c.fovY) / 2.0);
        ray.origin = c.from;
        ray.dir = glm::normalize(f + ndc.x * h * aspect * r + ndc.y * h * u);
        ray.tNear = c.nearPlane / glm::dot(ray.dir, f);
        ray.tFar = c.farPlane / glm::dot(ray.dir, f);
    }
    return ray;
}

// [t0, t1] of a ray inside the volume's index box [0, dims - 1] (t0 >= t1: a miss).
inline glm::dvec2 volumeSpan(const Volume& v, const Ray& ray) {
    const glm::dmat4 toIndex = glm::inverse(v.indexToWorld());
    const glm::dvec3 o = glm::dvec3(toIndex * glm::dvec4(ray.origin, 1.0));
    const glm::dvec3 d = glm::dvec3(toIndex * glm::dvec4(ray.dir, 0.0));
    double t0 = -INFINITY, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
        const double lo = v.dimensions[a] == 1 ? -0.5 : 0.0;
        const double hi = v.dimensions[a] == 1 ? 0.5 : v.dimensions[a] - 1.0;
        if (std::abs(d[a]) < 1e-300) {
            if (o[a] < lo || o[a] > hi)
                return {1.0, 0.0};
            continue;
        }
        const double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    return {t0, t1};
}

// Least-squares slope of log(error) against log(step): the observed order of convergence.
inline double observedOrder(const std::vector<double>& steps, const std::vector<double>& errors) {
    double mx = 0, my = 0;
    const double n = double(steps.size());
    for (std::size_t i = 0; i < steps.size(); ++i) {
        mx += std::log(steps[i]) / n;
        my += std::log(errors[i]) / n;
    }
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < steps.size(); ++i) {
        sxy += (std::log(steps[i]) - mx) * (std::log(errors[i]) - my);
        sxx += (std::log(steps[i]) - mx) * (std::log(steps[i]) - mx);
    }
    return sxy / sxx;
}

}  // namespace strata::test
