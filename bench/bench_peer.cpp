// The peer benchmark (issue 11): the same scenes rendered by Strata and by VTK's own OpenGL
// pipeline (vtkOpenGLGPUVolumeRayCastMapper, vtkOpenGLPolyDataMapper with dual depth peeling or
// without it), frame for frame in lockstep, with the same camera path, transfer function,
// sampling distance, shading and image size; reports the time per frame of each, their ratios,
// and how far their images differ.
//
//   xvfb-run -a -s "-screen 0 1024x1024x24" strata_bench_peer [--out DIR] [--quick]
//       [--frames N] [--warmup N] [--sizes 400,800] [--scenes analytic,heart] [--docs DIR]
//       [--check]
//
// Debian's VTK 9.1 renders through GLX, so it needs an X display (Xvfb: llvmpipe, like Strata's
// EGL surfaceless context). Both contexts live in this one process and take turns on its main
// thread: before each Strata frame VTK's GLX context is released and Strata's EGL context made
// current, before each VTK frame the reverse (libglvnd allows one current API per thread).
//
// Scenes:
//   analytic  a 128^3 sum of Gaussians with a ripple, ray cast with a piecewise-linear transfer
//             function, and five nested translucent iso-surfaces of it (Strata's IsoSurface,
//             VTK flying edges), about 400k triangles;
//   heart     workspaces/heart.json: its vessel iso-surface (IsoSurface at 190 of
//             data/carotid.vtk, 40 % opacity) and its 3D LIC volume, computed once by the
//             workspace's own network and handed to both renderers as data (volume shading off,
//             as on the VTK side; the workspace shades the LIC).
// Variants per scene and size (every renderer of one scene and size renders every frame, in a
// rotating order, so that the machine's load falls on all of them alike):
//   volume    Strata | VTK;
//   meshes    Strata | VTK dual depth peeling | VTK without peeling (its default then: one pass
//             of weighted blended order-independent transparency, approximate);
//   both      the same three with the volume;
//   opaque    the meshes at opacity 1: Strata (its depth pre-pass) | VTK (plain z-buffer).
// Time per frame: the median over the orbit's frames (after warm-up frames at the start
// camera) of the wall time from the camera change to the finished frame, glFinish included:
// Strata's plan.run() up to the HybridCompositor (capture and resolve; nothing reads its
// outputs, so it downloads nothing), VTK's Render() + WaitForCompletion() (rendering into its
// offscreen framebuffer, no read-back). Strata's GPU timer total is reported too. One image per
// scene, size and variant (the first orbit frame) is read back on both sides outside the timed
// region (Strata: from the image's texture) and written with the amplified difference.
//
// Output: DIR/peer.json (every figure), DIR/<scene>_<size>_<variant>_<renderer>.png and
// DIR/..._diff_<renderer>.png, the markdown tables on stdout, progress on stderr. --docs DIR
// also writes small strips (Strata | VTK | difference x 8) as DIR/peer_<scene>_<variant>.png.
// --check exits with 1 when an image pair that should agree differs by more than the bounds
// (see kMeanBound / kPixelBound).

#include <epoxy/gl.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkFloatArray.h>
#include <vtkGPUVolumeRayCastMapper.h>
#include <vtkImageData.h>
#include <vtkLight.h>
#include <vtkNew.h>
#include <vtkPiecewiseFunction.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkVersion.h>
#include <vtkVolume.h>
#include <vtkVolumeProperty.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "../tests/gl/render_fixture.h"
#include "analytic_field.h"
#include "core/json_format.h"
#include "core/output_file.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/context.h"
#include "glsl/mesh/shading_constants.h"
#include "hybrid/hybrid_module.h"
#include "io/image_io.h"
#include "io/srgb.h"
#include "io/vtk_polydata.h"
#include "plot.h"
#include "processors/geometry/iso_surface.h"
#include "processors/rendering/fragment_collector.h"
#include "processors/rendering/hybrid_compositor.h"

namespace strata::bench {
namespace {

// ---- options --------------------------------------------------------------------------------

struct Options {
    std::string out = STRATA_BENCH_RESULTS_DIR;
    std::string docs;
    std::vector<int> sizes = {400, 800};
    std::vector<std::string> scenes = {"analytic", "heart"};
    int frames = 7;
    int warmup = 2;
    int grid = 128;  // analytic volume
    bool quick = false;
    bool check = false;
};

// Image agreement bounds for --check, over RGB in 8-bit steps, for the pairs that compute the
// same image (Strata against VTK peeling, or against VTK for the volume and opaque variants).
// The renderers differ where they may: VTK samples a ray from where it enters the volume's
// box, Strata on planes k * dt from the eye (the same step, another phase); their lookup
// tables are sampled over other ranges and sizes; Strata stores fragment colours in 8 bits
// before blending; silhouettes rasterise the same triangles with other rounding. Measured:
// means 0.27-0.42 steps on the smooth analytic scene, 0.27-0.88 on the heart, whose LIC
// streaks are a voxel or two wide and meet a steep transfer function (up to 1.4 % of its
// pixels differ by more than 16 steps at their edges). Each mismatch met while writing this
// benchmark broke a bound: VTK's NATIVE table range (mean 24 steps), its peel limit 0 (8 steps,
// 21 % of the pixels), Strata's specular exponent handed to VTK's Phong unchanged (3.9 % of
// the pixels).
constexpr double kMeanBound = 2.0;
// Share of pixels that may differ by more than 16 steps (edges, silhouettes, LIC streaks).
constexpr double kPixelBound = 0.02;
// VTK's peel limit: far more than any scene here needs, so the occlusion query ends peeling.
constexpr int kMaxPeels = 1000;

double nowMs() {
    using namespace std::chrono;
    return duration<double, std::milli>(steady_clock::now().time_since_epoch()).count();
}

std::string loadAverage() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

void progress(const std::string& line) {
    std::fprintf(stderr, "strata_bench_peer: %s\n", line.c_str());
    std::fflush(stderr);
}

// ---- the two OpenGL contexts ----------------------------------------------------------------

// One thread, two window systems: Strata's EGL context and VTK's GLX contexts take turns.
class Contexts {
public:
    void useStrata() {
        if (vtk_) {
            vtk_->ReleaseCurrent();
            vtk_ = nullptr;
        }
        gl::Context::shared().makeCurrent();
    }
    void useVtk(vtkRenderWindow* window) {
        gl::Context::releaseCurrent();
        if (vtk_ && vtk_ != window)
            vtk_->ReleaseCurrent();
        window->MakeCurrent();
        vtk_ = window;
    }
    // Destroys a VTK window with its context current (VTK releases its resources), then
    // forgets it.
    void destroy(vtkSmartPointer<vtkRenderWindow>& window) {
        useVtk(window);
        window = nullptr;
        vtk_ = nullptr;
    }

private:
    vtkRenderWindow* vtk_ = nullptr;
};

// ---- scenes ---------------------------------------------------------------------------------

struct Scene {
    std::string name, description;
    std::vector<std::shared_ptr<const Mesh>> meshes;  // translucent, uniform colour each
    std::shared_ptr<const Volume> volume;             // with its VolumeStyle
    Camera camera;
    glm::dvec4 background{0.0, 0.0, 0.0, 1.0};
    std::size_t triangles = 0;
};

// Keeps what arrives on its inport.
template <typename Data, typename Port>
class DataCapture : public Processor {
public:
    explicit DataCapture(std::string id) : Processor(std::move(id)), port_("input") {
        addPort(port_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{std::string(Data::kDataTypeName) + "Capture", "Capture",
                                        "Bench", "Keeps its input"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override { data = port_.getData(); }
    std::shared_ptr<const Data> data;

private:
    Port port_;
};
using MeshCapture = DataCapture<Mesh, MeshInport>;
using VolumeCapture = DataCapture<Volume, VolumeInport>;

Scene analyticScene(const Options& o, const ProcessorFactory&) {
    Scene s;
    s.name = "analytic";
    const int n = o.grid;
    auto volume = std::make_shared<Volume>();
    volume->dimensions = glm::ivec3(n);
    volume->origin = glm::dvec3(-1.0);
    volume->spacing = glm::dvec3(2.0 / (n - 1));
    volume->fieldName = "analytic";
    volume->bytes.resize(volume->voxelCount() * sizeof(float));
    float* out = reinterpret_cast<float*>(volume->bytes.data());
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                *out++ =
                    bench::analyticField(volume->origin + volume->spacing * glm::dvec3(i, j, k));
    volume->updateStatistics();

    // Nested iso-surfaces with Strata's IsoSurface (VTK flying edges, gradient normals).
    const double isoValues[] = {0.1, 0.25, 0.45, 0.7, 1.0};
    const glm::vec3 colors[] = {{0.25f, 0.45f, 0.95f},
                                {0.2f, 0.8f, 0.75f},
                                {0.45f, 0.85f, 0.3f},
                                {0.95f, 0.75f, 0.2f},
                                {0.95f, 0.3f, 0.25f}};
    const float opacities[] = {0.2f, 0.25f, 0.3f, 0.35f, 0.45f};
    {
        Network net;
        auto& input = net.emplace<test::VolumeInput>("volume");
        input.set(volume);
        std::vector<std::string> targets;
        for (int i = 0; i < 5; ++i) {
            const std::string iso = "iso" + std::to_string(i), cap = "mesh" + std::to_string(i);
            net.emplace<IsoSurface>(iso);
            net.emplace<MeshCapture>(cap);
            net.get(iso).property("isoValue")->setJson(isoValues[i], iso);
            net.connect("volume.volume", iso + ".volume");
            net.connect(iso + ".mesh", cap + ".input");
            targets.push_back(cap);
        }
        net.compile(targets).run();
        for (int i = 0; i < 5; ++i) {
            auto mesh = std::make_shared<Mesh>(
                *static_cast<MeshCapture&>(net.get("mesh" + std::to_string(i))).data);
            mesh->color = colors[i];
            mesh->opacity = opacities[i];
            s.triangles += mesh->triangles.size();
            s.meshes.push_back(std::move(mesh));
        }
    }

    auto style = std::make_shared<VolumeStyle>();
    style->transferFunction = bench::analyticTransferFunction();
    style->samplingRate = 2.0;
    style->opacityScale = 1.0;
    style->shading = false;
    volume->style = style;
    s.volume = volume;

    s.camera.from = {0.0, -4.2, 1.3};
    s.camera.to = {0.0, 0.0, 0.0};
    s.camera.up = {0.0, 0.0, 1.0};
    s.camera.fovY = 35.0;
    s.camera.nearPlane = 0.1;
    s.camera.farPlane = 100.0;
    s.background = {0.05, 0.05, 0.07, 1.0};
    char d[256];
    std::snprintf(d, sizeof d,
                  "%d^3 sum of five Gaussians with a ripple (float), 5 nested iso-surfaces "
                  "(%zu triangles, opacity 0.2-0.45), 2 samples per voxel",
                  n, s.triangles);
    s.description = d;
    return s;
}

Scene heartScene(const ProcessorFactory& factory) {
    Scene s;
    s.name = "heart";
    Network net;
    const std::string file = std::string(STRATA_SOURCE_DIR) + "/workspaces/heart.json";
    Workspace::load(net, factory, file);
    // Volume shading off, as on the VTK side (the workspace shades the LIC).
    Workspace::applyAssignment(net, "licLook.shading=false");
    net.emplace<MeshCapture>("meshCapture");
    net.emplace<VolumeCapture>("volumeCapture");
    net.connect("vesselLook.output", "meshCapture.input");
    net.connect("licLook.output", "volumeCapture.input");
    const double t0 = nowMs();
    net.compile({"meshCapture", "volumeCapture"}).run();
    progress("heart: workspace network (iso-surface, noise, LIC) ran in " +
             std::to_string(int(nowMs() - t0)) + " ms");
    s.meshes.push_back(static_cast<MeshCapture&>(net.get("meshCapture")).data);
    s.volume = static_cast<VolumeCapture&>(net.get("volumeCapture")).data;
    s.triangles = s.meshes[0]->triangles.size();
    s.camera = static_cast<FragmentCollector&>(net.get("collect")).camera().get();
    const Json bg = net.get("compose").property("background")->toJson();
    s.background = {bg[0].get<double>(), bg[1].get<double>(), bg[2].get<double>(),
                    bg[3].get<double>()};
    const Volume& v = *s.volume;
    char d[320];
    std::snprintf(d, sizeof d,
                  "workspaces/heart.json: vessel iso-surface (%zu triangles, opacity %.1f) and the "
                  "3D LIC volume (%dx%dx%d, component x), 2 samples per reference length, volume "
                  "shading off",
                  s.triangles, double(s.meshes[0]->opacity), v.dimensions.x, v.dimensions.y,
                  v.dimensions.z);
    s.description = d;
    return s;
}

// ---- Strata ---------------------------------------------------------------------------------

enum class Variant { Volume, Meshes, Both, Opaque };
const char* variantName(Variant v) {
    switch (v) {
        case Variant::Volume:
            return "volume";
        case Variant::Meshes:
            return "meshes";
        case Variant::Both:
            return "both";
        case Variant::Opaque:
            return "opaque";
    }
    return "?";
}
bool hasMeshes(Variant v) {
    return v != Variant::Volume;
}
bool hasVolume(Variant v) {
    return v == Variant::Volume || v == Variant::Both;
}

struct Frame {
    double ms = 0;     // wall, camera change to finished frame
    double gpuMs = 0;  // Strata: the sum of its GPU timer queries
};

class Renderer {
public:
    virtual ~Renderer() = default;
    virtual std::string label() const = 0;
    virtual Frame render(const Camera& camera, Contexts& contexts) = 0;
    // The frame just rendered, premultiplied linear RGBA, row 0 at the top.
    virtual Image image(Contexts& contexts) = 0;
    virtual Json details() const { return Json::object(); }
};

class StrataRenderer : public Renderer {
public:
    StrataRenderer(const Scene& scene, Variant variant, int size) {
        collect_ = &network_.emplace<FragmentCollector>("collect");
        compose_ = &network_.emplace<HybridCompositor>("compose");
        network_.connect("collect.fragments", "compose.fragments");
        if (hasMeshes(variant)) {
            for (std::size_t i = 0; i < scene.meshes.size(); ++i) {
                const std::string id = "mesh" + std::to_string(i);
                auto& input = network_.emplace<test::MeshInput>(id);
                if (variant == Variant::Opaque) {
                    auto opaque = std::make_shared<Mesh>(*scene.meshes[i]);
                    opaque->opacity = 1.0f;
                    input.set(opaque);
                } else {
                    input.set(scene.meshes[i]);
                }
                network_.connect(id + ".mesh", "collect.meshes");
            }
        }
        if (hasVolume(variant)) {
            auto& input = network_.emplace<test::VolumeInput>("volume");
            input.set(scene.volume);
            network_.connect("volume.volume", "compose.volumes");
        }
        const glm::dvec4& bg = scene.background;
        compose_->property("background")->setJson(Json::array({bg.r, bg.g, bg.b, bg.a}), "bg");
        collect_->size().set({size, size});
        collect_->camera().set(scene.camera);
        // The timed frames run up to the compositor; nothing reads its outputs (see image()).
        plan_ = std::make_unique<ExecutionPlan>(network_.compile({"compose"}));
    }
    std::string label() const override { return "Strata"; }
    Frame render(const Camera& camera, Contexts& contexts) override {
        contexts.useStrata();
        glFinish();
        Frame f;
        const double t0 = nowMs();
        collect_->camera().set(camera);
        // Re-rendered even when the camera is the one of the frame before.
        collect_->invalidate(InvalidationLevel::Output);
        plan_->run();
        glFinish();
        f.ms = nowMs() - t0;
        f.gpuMs = totalGpuMilliseconds(collect_->statistics()) +
                  totalGpuMilliseconds(compose_->statistics());
        return f;
    }
    // Nothing reads the compositor's image outport during the timed frames, so it leaves the
    // image on the GPU (Image::texture) and downloads nothing; the frame just rendered is read
    // from that texture here, outside the timed region.
    Image image(Contexts& contexts) override {
        contexts.useStrata();
        const auto& port = static_cast<const ImageOutport&>(*compose_->outport("image"));
        const auto image = port.getData();
        if (!image)
            throw Error("peer benchmark: the compositor made no image");
        if (image->hasPixels())
            return *image;
        if (!image->texture)
            throw Error("peer benchmark: the compositor's image has neither pixels nor texture");
        const auto colors = image->texture->download<glm::vec4>(GL_RGBA, GL_FLOAT);
        Image out(image->width, image->height);
        for (int y = 0; y < out.height; ++y)  // GL's row 0 is the bottom row
            for (int x = 0; x < out.width; ++x)
                out.at(x, y) = colors[static_cast<std::size_t>(out.height - 1 - y) * out.width + x];
        return out;
    }
    Json details() const override {
        Json d = Json::object();
        const Json c = compose_->statistics();
        for (const char* key : {"meanDepthComplexity", "maxDepthComplexity", "fragments",
                                "overflowPixels", "volumeSamples", "volumeRays"}) {
            if (c.contains(key))
                d[key] = c[key];
        }
        d["collector"] = collect_->statistics();
        d["compositor"] = c;
        return d;
    }

private:
    Network network_;
    FragmentCollector* collect_;
    HybridCompositor* compose_;
    std::unique_ptr<ExecutionPlan> plan_;
};

// ---- VTK ------------------------------------------------------------------------------------

// The scalar the style shows, as one float component (VTK shows component 0 of what it gets).
vtkSmartPointer<vtkImageData> toImageData(const Volume& v) {
    if (v.orientation != glm::dmat3(1.0))
        throw Error("peer benchmark: oblique volumes are not handed to VTK");
    const VolumeStyle::Scalar scalar = v.style ? v.style->scalar : VolumeStyle::Scalar::Value;
    int component = 0;
    if (scalar == VolumeStyle::Scalar::Y)
        component = 1;
    else if (scalar == VolumeStyle::Scalar::Z)
        component = 2;
    else if (scalar == VolumeStyle::Scalar::Magnitude)
        throw Error("peer benchmark: magnitude volumes are not handed to VTK");
    auto image = vtkSmartPointer<vtkImageData>::New();
    image->SetDimensions(v.dimensions.x, v.dimensions.y, v.dimensions.z);
    image->SetOrigin(v.origin.x, v.origin.y, v.origin.z);
    image->SetSpacing(v.spacing.x, v.spacing.y, v.spacing.z);
    auto values = vtkSmartPointer<vtkFloatArray>::New();
    values->SetName("scalars");
    values->SetNumberOfTuples(static_cast<vtkIdType>(v.voxelCount()));
    std::size_t i = 0;
    for (int z = 0; z < v.dimensions.z; ++z)
        for (int y = 0; y < v.dimensions.y; ++y)
            for (int x = 0; x < v.dimensions.x; ++x, ++i)
                values->SetValue(static_cast<vtkIdType>(i),
                                 static_cast<float>(v.value(x, y, z, component)));
    image->GetPointData()->SetScalars(values);
    return image;
}

// Data shared by every VTK renderer of one scene (each window uploads its own copy).
struct VtkScene {
    std::vector<vtkSmartPointer<vtkPolyData>> meshes;
    vtkSmartPointer<vtkImageData> volume;
    double referenceLength = 1;
    explicit VtkScene(const Scene& s) {
        for (const auto& m : s.meshes)
            meshes.push_back(toVtkPolyData(*m));
        volume = toImageData(*s.volume);
        referenceLength = std::cbrt(std::abs(glm::determinant(s.volume->indexToWorld())));
    }
};

class VtkRenderer : public Renderer {
public:
    enum class Translucency { None, Peeling, Unpeeled };

    VtkRenderer(const Scene& scene, const VtkScene& data, Variant variant,
                Translucency translucency, int size, Contexts& contexts)
        : variant_(variant), translucency_(translucency), size_(size) {
        window_ = vtkSmartPointer<vtkRenderWindow>::New();
        window_->SetOffScreenRendering(1);
        window_->SetMultiSamples(0);  // Strata does not multisample
        window_->SetSize(size, size);
        renderer_ = vtkSmartPointer<vtkRenderer>::New();
        window_->AddRenderer(renderer_);
        renderer_->SetBackground(scene.background.r, scene.background.g, scene.background.b);
        renderer_->SetBackgroundAlpha(scene.background.a);
        // Strata's headlight is a point light at the eye, Blinn-Phong (L = V = H per fragment):
        // here a positional light at the eye, not a spot, without attenuation. VTK's
        // positional lights use Phong's reflection vector, R.V = cos(2 theta) where Strata has
        // N.H = cos(theta), so the exponent is a quarter of Strata's (the usual Blinn-Phong to
        // Phong conversion: the same highlight to second order in theta, within 0.02 of it
        // everywhere). VTK's plain headlight would use the view axis instead of the direction
        // to each fragment, which moves the highlights off-centre.
        auto light = vtkSmartPointer<vtkLight>::New();
        light->SetLightTypeToHeadlight();
        light->SetPositional(true);
        light->SetConeAngle(180.0);
        light->SetAttenuationValues(1.0, 0.0, 0.0);
        light->SetIntensity(1.0);
        light->SetColor(1.0, 1.0, 1.0);
        renderer_->AddLight(light);
        renderer_->AutomaticLightCreationOff();
        renderer_->TwoSidedLightingOn();
        if (translucency == Translucency::Peeling) {
            renderer_->SetUseDepthPeeling(1);
            renderer_->SetUseDepthPeelingForVolumes(hasVolume(variant));
            // Until a peel writes no pixel (occlusion ratio 0): exact, like the A-buffer. VTK
            // 9.1's dual depth peeling stops when CurrentPeel >= MaximumNumberOfPeels, so 0
            // (documented as "no limit") would stop after the first peel.
            renderer_->SetMaximumNumberOfPeels(kMaxPeels);
            renderer_->SetOcclusionRatio(0.0);
        } else {
            renderer_->SetUseDepthPeeling(0);
        }
        if (hasMeshes(variant)) {
            for (std::size_t i = 0; i < data.meshes.size(); ++i) {
                const Mesh& m = *scene.meshes[i];
                auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
                mapper->SetInputData(data.meshes[i]);
                mapper->ScalarVisibilityOff();
                mapper->StaticOn();
                auto actor = vtkSmartPointer<vtkActor>::New();
                actor->SetMapper(mapper);
                vtkProperty* p = actor->GetProperty();
                p->SetColor(m.color.r, m.color.g, m.color.b);  // sets ambient/diffuse/specular
                p->SetSpecularColor(1.0, 1.0, 1.0);
                p->SetAmbient(STRATA_SHADING_AMBIENT);
                p->SetDiffuse(STRATA_SHADING_DIFFUSE);
                p->SetSpecular(STRATA_SHADING_SPECULAR);
                p->SetSpecularPower(STRATA_SHADING_SHININESS / 4.0);
                p->SetInterpolationToPhong();
                p->SetOpacity(variant == Variant::Opaque ? 1.0 : double(m.opacity));
                p->BackfaceCullingOff();
                renderer_->AddActor(actor);
            }
        }
        if (hasVolume(variant)) {
            const VolumeStyle& style = *scene.volume->style;
            const TransferFunction& tf = style.transferFunction;
            auto color = vtkSmartPointer<vtkColorTransferFunction>::New();
            auto opacity = vtkSmartPointer<vtkPiecewiseFunction>::New();
            color->SetColorSpaceToRGB();
            color->ClampingOn();
            opacity->ClampingOn();
            // The same piecewise-linear function: Strata's points, and its values at the ends of
            // its range (Strata's lookup table covers `range` and holds the end colours
            // outside it).
            std::vector<double> at = {tf.range.x};
            for (const auto& p : tf.points)
                if (p.value > tf.range.x && p.value < tf.range.y)
                    at.push_back(p.value);
            at.push_back(tf.range.y);
            for (double x : at) {
                const glm::dvec4 c = tf.sample(x);
                color->AddRGBPoint(x, c.r, c.g, c.b);
                opacity->AddPoint(x, c.a);
            }
            auto property = vtkSmartPointer<vtkVolumeProperty>::New();
            property->SetColor(color);
            property->SetScalarOpacity(opacity);
            property->SetInterpolationTypeToLinear();
            property->ShadeOff();
            // Strata: opacity per reference length h, scaled by opacityScale; VTK: opacity per
            // unit distance.
            property->SetScalarOpacityUnitDistance(data.referenceLength / style.opacityScale);
            auto mapper = vtkSmartPointer<vtkGPUVolumeRayCastMapper>::New();
            mapper->SetInputData(data.volume);
            mapper->SetBlendModeToComposite();
            mapper->SetAutoAdjustSampleDistances(0);
            mapper->SetLockSampleDistanceToInputSpacing(0);
            mapper->SetSampleDistance(data.referenceLength / style.samplingRate);
            mapper->SetImageSampleDistance(1.0);
            mapper->SetUseJittering(0);
            // VTK's default: its tables span the data's range, where the function above holds
            // (clamped to its end points, as Strata's table holds its end colours). With
            // NATIVE (tables over the function's range) VTK 9.1 looked values up as if the
            // table spanned the data's range: the heart's LIC, whose values reach 0.53 over a
            // function on [0, 0.1], came out 24 steps darker on average.
            mapper->SetColorRangeType(vtkGPUVolumeRayCastMapper::SCALAR);
            mapper->SetScalarOpacityRangeType(vtkGPUVolumeRayCastMapper::SCALAR);
            volume_ = vtkSmartPointer<vtkVolume>::New();
            volume_->SetMapper(mapper);
            volume_->SetProperty(property);
            renderer_->AddVolume(volume_);
        }
        contexts.useVtk(window_);
    }
    std::string label() const override {
        if (variant_ == Variant::Volume || variant_ == Variant::Opaque)
            return "VTK";
        return translucency_ == Translucency::Peeling ? "VTK peeling" : "VTK unpeeled";
    }
    Frame render(const Camera& c, Contexts& contexts) override {
        contexts.useVtk(window_);
        window_->WaitForCompletion();
        Frame f;
        const double t0 = nowMs();
        vtkCamera* camera = renderer_->GetActiveCamera();
        camera->SetPosition(c.from.x, c.from.y, c.from.z);
        camera->SetFocalPoint(c.to.x, c.to.y, c.to.z);
        camera->SetViewUp(c.up.x, c.up.y, c.up.z);
        camera->SetViewAngle(c.fovY);
        camera->SetClippingRange(c.nearPlane, c.farPlane);
        window_->Render();
        window_->WaitForCompletion();
        f.ms = nowMs() - t0;
        double range[2];
        camera->GetClippingRange(range);
        if (std::abs(range[0] - c.nearPlane) > 1e-9 || std::abs(range[1] - c.farPlane) > 1e-6)
            throw Error("VTK changed the clipping range");
        usedPeeling_ = renderer_->GetLastRenderingUsedDepthPeeling() != 0;
        return f;
    }
    Image image(Contexts& contexts) override {
        contexts.useVtk(window_);
        auto pixels = vtkSmartPointer<vtkUnsignedCharArray>::New();
        window_->GetRGBACharPixelData(0, 0, size_ - 1, size_ - 1, 0, pixels);
        Image image(size_, size_);
        for (int y = 0; y < size_; ++y) {
            for (int x = 0; x < size_; ++x) {
                const unsigned char* p =
                    pixels->GetPointer(4 * (static_cast<vtkIdType>(size_ - 1 - y) * size_ + x));
                image.at(x, y) = glm::vec4(p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f, 1.0f);
            }
        }
        return image;
    }
    Json details() const override {
        return {{"usedDepthPeeling", usedPeeling_},
                {"multiSamples", window_->GetMultiSamples()},
                {"offScreen", window_->GetOffScreenRendering() != 0}};
    }
    void destroy(Contexts& contexts) {
        volume_ = nullptr;
        renderer_ = nullptr;
        contexts.destroy(window_);
    }

private:
    Variant variant_;
    Translucency translucency_;
    int size_;
    bool usedPeeling_ = false;
    vtkSmartPointer<vtkRenderWindow> window_;
    vtkSmartPointer<vtkRenderer> renderer_;
    vtkSmartPointer<vtkVolume> volume_;
};

// ---- images ---------------------------------------------------------------------------------

struct Difference {
    double max = 0, mean = 0, over16 = 0;  // 8-bit steps; share of pixels with a step > 16
};

Difference difference(const Image& a, const Image& b) {
    Difference d;
    double sum = 0;
    std::size_t over = 0;
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        double pixelMax = 0;
        for (int k = 0; k < 3; ++k) {
            const double e = 255.0 * std::abs(double(std::clamp(a.color[i][k], 0.0f, 1.0f)) -
                                              double(std::clamp(b.color[i][k], 0.0f, 1.0f)));
            sum += e;
            pixelMax = std::max(pixelMax, e);
        }
        d.max = std::max(d.max, pixelMax);
        over += pixelMax > 16.0 ? 1 : 0;
    }
    d.mean = sum / (3.0 * double(a.color.size()));
    d.over16 = double(over) / double(a.color.size());
    return d;
}

constexpr float kDiffGain = 8.0f;

// |a - b| x kDiffGain per channel, as 8-bit values (the PNG shows the amplified steps).
Image differenceImage(const Image& a, const Image& b) {
    Image d(a.width, a.height);
    for (std::size_t i = 0; i < a.color.size(); ++i) {
        for (int k = 0; k < 3; ++k) {
            const float e = kDiffGain * std::abs(std::clamp(a.color[i][k], 0.0f, 1.0f) -
                                                 std::clamp(b.color[i][k], 0.0f, 1.0f));
            d.color[i][k] = srgbToLinear(std::min(1.0f, e));
        }
        d.color[i].a = 1.0f;
    }
    return d;
}

// Images side by side, each halved (2x2 box filter) when `halve`.
Image strip(const std::vector<const Image*>& images, bool halve) {
    const int f = halve ? 2 : 1;
    const int w = images[0]->width / f, h = images[0]->height / f, gap = 4;
    Image out(int(images.size()) * w + gap * (int(images.size()) - 1), h);
    for (auto& c : out.color)
        c = glm::vec4(1.0f);
    for (std::size_t n = 0; n < images.size(); ++n) {
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                glm::vec4 sum(0.0f);
                for (int dy = 0; dy < f; ++dy)
                    for (int dx = 0; dx < f; ++dx)
                        sum += images[n]->at(x * f + dx, y * f + dy);
                out.at(int(n) * (w + gap) + x, y) = sum / float(f * f);
            }
        }
    }
    return out;
}

// ---- one scene at one size ------------------------------------------------------------------

struct Result {
    std::string label;
    Variant variant;
    std::vector<Frame> frames;
    double medianMs = 0, medianGpuMs = 0;
    Json details;
};

struct Group {
    std::string scene;
    int size = 0;
    std::vector<Result> results;
    Json images = Json::array();
    std::string loadBefore, loadAfter;
    double seconds = 0;
    const Result* find(Variant v, const std::string& label) const {
        for (const auto& r : results)
            if (r.variant == v && r.label == label)
                return &r;
        return nullptr;
    }
};

Camera orbitCamera(const Camera& start, int frame, int frames) {
    Camera c = start;
    if (frame > 0)
        c.orbit(360.0 * frame / frames, 0.0);
    return c;
}

bool imagesPass(const Difference& d) {
    return d.mean <= kMeanBound && d.over16 <= kPixelBound;
}

Group runGroup(const Scene& scene, const VtkScene& vtkData, int size, const Options& o,
               Contexts& contexts, bool& checkFailed) {
    using T = VtkRenderer::Translucency;
    Group g;
    g.scene = scene.name;
    g.size = size;
    std::vector<std::unique_ptr<Renderer>> renderers;
    std::vector<Variant> variants;
    std::vector<VtkRenderer*> vtkRenderers;
    auto addStrata = [&](Variant v) {
        contexts.useStrata();
        renderers.push_back(std::make_unique<StrataRenderer>(scene, v, size));
        variants.push_back(v);
    };
    auto addVtk = [&](Variant v, T t) {
        auto r = std::make_unique<VtkRenderer>(scene, vtkData, v, t, size, contexts);
        vtkRenderers.push_back(r.get());
        renderers.push_back(std::move(r));
        variants.push_back(v);
    };
    addStrata(Variant::Volume);
    addVtk(Variant::Volume, T::None);
    addStrata(Variant::Meshes);
    addVtk(Variant::Meshes, T::Peeling);
    addVtk(Variant::Meshes, T::Unpeeled);
    addStrata(Variant::Both);
    addVtk(Variant::Both, T::Peeling);
    addVtk(Variant::Both, T::Unpeeled);
    addStrata(Variant::Opaque);
    addVtk(Variant::Opaque, T::None);

    const std::size_t n = renderers.size();
    std::vector<std::vector<Frame>> frames(n);
    std::vector<Image> images(n);
    g.loadBefore = loadAverage();
    const double start = nowMs();
    for (int f = -o.warmup; f < o.frames; ++f) {
        const Camera camera = orbitCamera(scene.camera, std::max(f, 0), o.frames);
        const double t0 = nowMs();
        for (std::size_t k = 0; k < n; ++k) {
            // A rotating order: each renderer takes every place in turn.
            const std::size_t r = (k + std::size_t(f + o.warmup)) % n;
            const Frame frame = renderers[r]->render(camera, contexts);
            if (f >= 0)
                frames[r].push_back(frame);
            if (f == 0)
                images[r] = renderers[r]->image(contexts);
        }
        char line[200];
        std::snprintf(line, sizeof line, "%s %d^2: %s frame %d/%d (%.1f s, load %s)",
                      scene.name.c_str(), size, f < 0 ? "warm-up" : "orbit",
                      f < 0 ? f + o.warmup + 1 : f + 1, f < 0 ? o.warmup : o.frames,
                      (nowMs() - t0) / 1000.0, loadAverage().c_str());
        progress(line);
    }
    g.seconds = (nowMs() - start) / 1000.0;
    g.loadAfter = loadAverage();
    for (std::size_t r = 0; r < n; ++r) {
        Result res;
        res.label = renderers[r]->label();
        res.variant = variants[r];
        res.frames = frames[r];
        std::vector<double> ms, gpu;
        for (const Frame& fr : frames[r]) {
            ms.push_back(fr.ms);
            gpu.push_back(fr.gpuMs);
        }
        res.medianMs = median(ms);
        res.medianGpuMs = median(gpu);
        res.details = renderers[r]->details();
        g.results.push_back(std::move(res));
    }

    // Images: each VTK image against Strata's of the same variant.
    std::filesystem::create_directories(o.out);
    const std::string base = o.out + "/" + scene.name + "_" + std::to_string(size) + "_";
    auto fileLabel = [](std::string s) {
        for (char& ch : s)
            ch = ch == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        return s;
    };
    for (std::size_t r = 0; r < n; ++r) {
        const std::string name =
            base + variantName(variants[r]) + "_" + fileLabel(renderers[r]->label()) + ".png";
        writeImage(images[r], name, ImageFormat::Png, "strata_bench_peer");
    }
    for (std::size_t s = 0; s < n; ++s) {
        if (renderers[s]->label() != "Strata")
            continue;
        for (std::size_t r = 0; r < n; ++r) {
            if (r == s || variants[r] != variants[s])
                continue;
            const std::string vtkLabel = renderers[r]->label();
            const Difference d = difference(images[s], images[r]);
            const std::string name =
                base + variantName(variants[s]) + "_diff_" + fileLabel(vtkLabel) + ".png";
            writeImage(differenceImage(images[s], images[r]), name, ImageFormat::Png,
                       "strata_bench_peer");
            // Pairs that compute the same image: all but VTK's unpeeled (approximate) blending.
            const bool shouldAgree = vtkLabel != "VTK unpeeled";
            const bool pass = imagesPass(d);
            if (o.check && shouldAgree && !pass)
                checkFailed = true;
            g.images.push_back({{"variant", variantName(variants[s])},
                                {"against", vtkLabel},
                                {"maxDifference", d.max},
                                {"meanDifference", d.mean},
                                {"pixelsOver16", d.over16},
                                {"shouldAgree", shouldAgree},
                                {"withinBounds", pass},
                                {"difference", std::filesystem::path(name).filename().string()}});
        }
    }
    // Docs: Strata | each VTK image | its difference x kDiffGain, halved, at the first size.
    if (!o.docs.empty() && size == o.sizes.front()) {
        for (std::size_t s = 0; s < n; ++s) {
            if (renderers[s]->label() != "Strata" || variants[s] == Variant::Opaque)
                continue;
            std::vector<Image> panels = {images[s]};
            for (std::size_t r = 0; r < n; ++r) {
                if (r != s && variants[r] == variants[s]) {
                    panels.push_back(images[r]);
                    panels.push_back(differenceImage(images[s], images[r]));
                }
            }
            std::vector<const Image*> pointers;
            for (const Image& p : panels)
                pointers.push_back(&p);
            std::filesystem::create_directories(o.docs);
            writeImage(strip(pointers, size > 300),
                       o.docs + "/peer_" + scene.name + "_" + variantName(variants[s]) + ".png",
                       ImageFormat::Png, "strata_bench_peer");
        }
    }
    // VTK windows first (their contexts made current to release them), then Strata's.
    for (auto& r : renderers) {
        if (auto* v = dynamic_cast<VtkRenderer*>(r.get())) {
            v->destroy(contexts);
            r.reset();
        }
    }
    contexts.useStrata();
    renderers.clear();
    return g;
}

// ---- reporting ------------------------------------------------------------------------------

std::string fmt(double v, const char* f = "%.1f") {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

// a / b: the ratio of the medians, and the median of the per-frame ratios (both renderers drew
// frame f in the same round, so the load of that moment falls on both).
struct Ratio {
    double ofMedians = 0, perFrame = 0;
    bool valid = false;
};
Ratio ratioOf(const Result* a, const Result* b) {
    Ratio r;
    if (!a || !b || b->medianMs <= 0)
        return r;
    r.valid = true;
    r.ofMedians = a->medianMs / b->medianMs;
    std::vector<double> perFrame;
    for (std::size_t f = 0; f < std::min(a->frames.size(), b->frames.size()); ++f)
        perFrame.push_back(a->frames[f].ms / b->frames[f].ms);
    r.perFrame = median(perFrame);
    return r;
}
Json toJson(const Ratio& r) {
    if (!r.valid)
        return nullptr;
    return {{"ofMedians", r.ofMedians}, {"medianPerFrame", r.perFrame}};
}
std::string show(const Ratio& r) {
    return r.valid ? fmt(r.ofMedians, "%.2f") + " (" + fmt(r.perFrame, "%.2f") + ")"
                   : std::string("-");
}

Json toJson(const Group& g) {
    Json j;
    j["scene"] = g.scene;
    j["size"] = g.size;
    j["loadAverageBefore"] = g.loadBefore;
    j["loadAverageAfter"] = g.loadAfter;
    j["seconds"] = g.seconds;
    j["renderers"] = Json::array();
    for (const auto& r : g.results) {
        Json e;
        e["variant"] = variantName(r.variant);
        e["renderer"] = r.label;
        e["medianMs"] = r.medianMs;
        if (r.label == "Strata")
            e["medianGpuMs"] = r.medianGpuMs;
        e["framesMs"] = Json::array();
        for (const auto& f : r.frames)
            e["framesMs"].push_back(f.ms);
        e["details"] = r.details;
        j["renderers"].push_back(e);
    }
    auto ratio = [&](Variant v, const char* over, const char* under) {
        return toJson(ratioOf(g.find(v, over), g.find(v, under)));
    };
    j["ratios"] = {
        {"volume: Strata / VTK", ratio(Variant::Volume, "Strata", "VTK")},
        {"meshes: VTK peeling / Strata", ratio(Variant::Meshes, "VTK peeling", "Strata")},
        {"meshes: VTK unpeeled / Strata", ratio(Variant::Meshes, "VTK unpeeled", "Strata")},
        {"both: VTK peeling / Strata", ratio(Variant::Both, "VTK peeling", "Strata")},
        {"both: VTK unpeeled / Strata", ratio(Variant::Both, "VTK unpeeled", "Strata")},
        {"opaque: VTK / Strata", ratio(Variant::Opaque, "VTK", "Strata")}};
    const Result* sm = g.find(Variant::Meshes, "Strata");
    j["ratios"]["meshes Strata / opaque Strata"] =
        toJson(ratioOf(sm, g.find(Variant::Opaque, "Strata")));
    j["ratios"]["meshes Strata / opaque VTK"] = toJson(ratioOf(sm, g.find(Variant::Opaque, "VTK")));
    j["images"] = g.images;
    return j;
}

void printTables(const std::vector<Group>& groups, const std::vector<Scene>& scenes) {
    std::printf(
        "\n### Time per frame (ms, median) and ratios (of the medians; in brackets the median "
        "of the per-frame ratios)\n\n");
    std::printf(
        "| scene | size | variant | Strata ms (GPU ms) | VTK ms | VTK peeling ms | VTK unpeeled "
        "ms | Strata / VTK | VTK peeling / Strata | VTK unpeeled / Strata |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Group& g : groups) {
        for (Variant v : {Variant::Volume, Variant::Meshes, Variant::Both, Variant::Opaque}) {
            const Result* s = g.find(v, "Strata");
            const Result* a = g.find(v, "VTK");
            const Result* p = g.find(v, "VTK peeling");
            const Result* u = g.find(v, "VTK unpeeled");
            auto ms = [](const Result* r) { return r ? fmt(r->medianMs) : std::string("-"); };
            std::printf("| %s | %d^2 | %s | %s (%s) | %s | %s | %s | %s | %s | %s |\n",
                        g.scene.c_str(), g.size, variantName(v), ms(s).c_str(),
                        fmt(s->medianGpuMs).c_str(), ms(a).c_str(), ms(p).c_str(), ms(u).c_str(),
                        show(ratioOf(s, a)).c_str(), show(ratioOf(p, s)).c_str(),
                        show(ratioOf(u, s)).c_str());
        }
    }
    std::printf("\n### Translucent meshes against an opaque render of the same triangles\n\n");
    std::printf(
        "| scene | size | fragments per covered pixel (mean, max) | Strata meshes ms | Strata "
        "opaque ms | VTK opaque ms | Strata meshes / Strata opaque | Strata meshes / VTK opaque "
        "|\n|---|---|---|---|---|---|---|---|\n");
    for (const Group& g : groups) {
        const Result* sm = g.find(Variant::Meshes, "Strata");
        const Result* so = g.find(Variant::Opaque, "Strata");
        const Result* vo = g.find(Variant::Opaque, "VTK");
        const Json& c = sm->details["compositor"];
        std::printf("| %s | %d^2 | %.1f, %d | %s | %s | %s | %s | %s |\n", g.scene.c_str(), g.size,
                    c.value("meanDepthComplexityCovered", 0.0), c.value("maxDepthComplexity", 0),
                    fmt(sm->medianMs).c_str(), fmt(so->medianMs).c_str(), fmt(vo->medianMs).c_str(),
                    show(ratioOf(sm, so)).c_str(), show(ratioOf(sm, vo)).c_str());
    }
    std::printf(
        "\n### Targets (ratio of the medians; in brackets the median of the per-frame ratios)\n\n"
        "| target | scene | size | measured | |\n|---|---|---|---|---|\n");
    for (const Group& g : groups) {
        auto row = [&](const char* target, const Ratio& r, bool met) {
            std::printf("| %s | %s | %d^2 | %s | %s |\n", target, g.scene.c_str(), g.size,
                        show(r).c_str(), met ? "met" : "missed");
        };
        const Ratio volume =
            ratioOf(g.find(Variant::Volume, "Strata"), g.find(Variant::Volume, "VTK"));
        row("volume only: Strata / VTK <= 1.0", volume, volume.ofMedians <= 1.0);
        const Ratio peel =
            ratioOf(g.find(Variant::Both, "VTK peeling"), g.find(Variant::Both, "Strata"));
        row("meshes with the volume: VTK peeling / Strata >= 10", peel, peel.ofMedians >= 10.0);
        const Ratio unpeeled =
            ratioOf(g.find(Variant::Both, "Strata"), g.find(Variant::Both, "VTK unpeeled"));
        row("meshes with the volume: Strata / VTK unpeeled <= 1.0", unpeeled,
            unpeeled.ofMedians <= 1.0);
        const Ratio opaque =
            ratioOf(g.find(Variant::Meshes, "Strata"), g.find(Variant::Opaque, "Strata"));
        row("meshes only: Strata / Strata opaque <= 1.5", opaque, opaque.ofMedians <= 1.5);
    }
    std::printf(
        "\n### Images: Strata against VTK (first orbit frame; 8-bit steps over RGB)\n\n"
        "| scene | size | variant | against | max | mean | pixels > 16 |\n"
        "|---|---|---|---|---|---|---|\n");
    for (const Group& g : groups) {
        for (const auto& im : g.images) {
            std::printf("| %s | %d^2 | %s | %s | %.0f | %.2f | %.2f %% |\n", g.scene.c_str(),
                        g.size, im["variant"].get<std::string>().c_str(),
                        im["against"].get<std::string>().c_str(), im["maxDifference"].get<double>(),
                        im["meanDifference"].get<double>(),
                        100.0 * im["pixelsOver16"].get<double>());
        }
    }
    std::printf("\nScenes:\n");
    for (const Scene& s : scenes)
        std::printf("- %s: %s\n", s.name.c_str(), s.description.c_str());
    std::fflush(stdout);
}

std::vector<int> parseSizes(const std::string& text) {
    std::vector<int> sizes;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
        sizes.push_back(std::stoi(item));
    return sizes;
}

std::vector<std::string> parseList(const std::string& text) {
    std::vector<std::string> items;
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ','))
        items.push_back(item);
    return items;
}

int run(Options o) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    Contexts contexts;
    contexts.useStrata();
    const gl::ContextInfo strataInfo = gl::Context::shared().info();

    Json json;
    json["command"] = "strata_bench_peer";
    json["vtkVersion"] = vtkVersion::GetVTKVersion();
    json["strataRenderer"] =
        strataInfo.platform + ", " + strataInfo.renderer + ", " + strataInfo.version;
    json["frames"] = o.frames;
    json["warmup"] = o.warmup;
    json["quick"] = o.quick;
    std::vector<Scene> scenes;
    for (const std::string& name : o.scenes) {
        const double t0 = nowMs();
        if (name == "analytic")
            scenes.push_back(analyticScene(o, factory));
        else if (name == "heart")
            scenes.push_back(heartScene(factory));
        else
            throw UsageError("unknown scene '" + name + "' (analytic, heart)");
        progress(name + ": " + scenes.back().description + " (built in " +
                 std::to_string(int(nowMs() - t0)) + " ms)");
    }
    std::vector<Group> groups;
    bool checkFailed = false;
    bool first = true;
    for (const Scene& scene : scenes) {
        const VtkScene vtkData(scene);
        for (int size : o.sizes) {
            groups.push_back(runGroup(scene, vtkData, size, o, contexts, checkFailed));
            if (first) {
                // The VTK side's OpenGL, asked while one of its contexts is current.
                auto probe = vtkSmartPointer<vtkRenderWindow>::New();
                probe->SetOffScreenRendering(1);
                probe->SetSize(16, 16);
                probe->AddRenderer(vtkSmartPointer<vtkRenderer>::New());
                contexts.useVtk(probe);
                probe->Render();
                const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
                const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
                json["vtkRenderer"] = std::string("GLX, ") + (renderer ? renderer : "?") + ", " +
                                      (version ? version : "?");
                contexts.destroy(probe);
                contexts.useStrata();
                first = false;
            }
            json["groups"].push_back(toJson(groups.back()));
            json["scenes"][scene.name] = scene.description;
            std::filesystem::create_directories(o.out);
            writeOutputFile(o.out + "/peer.json", formatJson(json) + "\n");
        }
    }
    std::printf("Strata: %s\nVTK %s: %s\nmedian of %d orbit frames after %d warm-up frames\n",
                json["strataRenderer"].get<std::string>().c_str(), vtkVersion::GetVTKVersion(),
                json.value("vtkRenderer", std::string("?")).c_str(), o.frames, o.warmup);
    printTables(groups, scenes);
    progress("wrote " + o.out + "/peer.json");
    if (checkFailed) {
        progress("image check failed: a pair that should agree differs by more than mean " +
                 fmt(kMeanBound) + " steps or " + fmt(100 * kPixelBound) +
                 " % of pixels by more than 16 steps (see peer.json)");
        return 1;
    }
    return 0;
}

}  // namespace
}  // namespace strata::bench

int main(int argc, char** argv) {
    using namespace strata;
    bench::Options o;
    bool framesSet = false, sizesSet = false, warmupSet = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc)
                throw UsageError(a + " needs a value");
            return argv[++i];
        };
        try {
            if (a == "--out")
                o.out = next();
            else if (a == "--docs")
                o.docs = next();
            else if (a == "--quick")
                o.quick = true;
            else if (a == "--check")
                o.check = true;
            else if (a == "--frames")
                o.frames = std::stoi(next()), framesSet = true;
            else if (a == "--warmup")
                o.warmup = std::stoi(next()), warmupSet = true;
            else if (a == "--sizes")
                o.sizes = bench::parseSizes(next()), sizesSet = true;
            else if (a == "--scenes")
                o.scenes = bench::parseList(next());
            else
                throw UsageError("unknown argument '" + a + "'");
        } catch (const std::exception& e) {
            std::fprintf(stderr,
                         "strata_bench_peer: %s\nusage: strata_bench_peer [--out DIR] [--quick] "
                         "[--frames N] [--warmup N] [--sizes 400,800] [--scenes analytic,heart] "
                         "[--docs DIR] [--check]\n",
                         e.what());
            return 2;
        }
    }
    if (o.quick) {
        if (!framesSet)
            o.frames = 2;
        if (!warmupSet)
            o.warmup = 1;
        if (!sizesSet)
            o.sizes = {160};
        o.grid = 64;
    }
    if (o.frames < 1 || o.warmup < 0 || o.sizes.empty()) {
        std::fprintf(stderr, "strata_bench_peer: --frames must be >= 1, --warmup >= 0\n");
        return 2;
    }
    try {
        return bench::run(o);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "strata_bench_peer: %s\n", e.what());
        return 1;
    }
}
