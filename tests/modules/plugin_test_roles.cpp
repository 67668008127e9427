// plugin_test_roles: a plugin module whose processors have the engine's roles (data/roles.h)
// and are nothing like the shipped ones, so that the front doors can be seen to find them by
// role: TestView owns a view (ViewRole) and draws it as a flat image that tells the camera's
// azimuth, the sweep's tint and whether the camera moves; TestTextWriter writes one text file
// per run (FrameWriterRole) naming what it got. Their properties have names of their own
// (resolution, eye, frame, busy; number, tag): the front doors go through the roles.
//
// It also registers a volume file format, ".tvol": a first line "tvol NX NY NZ", then the
// NX * NY * NZ values as text (x fastest), on the unit grid at the origin. VolumeSource then
// reads it like a built-in format, and a hostile header fails as the built-in text formats do.
// And a mesh file format, ".tmesh", read by MeshSource and written by MeshWriter: a first line
// "tmesh N", then N triangles of nine numbers (three corners), each corner its own vertex.
//
// tests/modules/test_modules.cpp (strata run --size, --fit, --orbit, --frames, --sweep,
// --interactive, and VolumeSource on a .tvol file) and tests/editor/test_session.cpp (the
// editor's camera and preview) use it.

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/output_file.h"
#include "core/processor.h"
#include "core/strings.h"
#include "data/roles.h"
#include "hybrid/module.h"
#include "io/mesh_reader.h"
#include "io/reader_support.h"
#include "io/volume_reader.h"
#include "io/vtk_mesh_writer.h"
#include "ports/image_port.h"
#include "processors/output/output_name.h"

namespace plugin_test_roles {
namespace {

using namespace strata;

// Every pixel: (azimuth of the eye about the target, in turns [0, 1); tint; 1 while the camera
// moves, else 0; 1). Framing (fit) puts the eye at distance 10 from the target, keeping its
// direction: the camera the view renders with, which renderedCamera() reports.
class TestView : public Processor, public ViewRole {
public:
    explicit TestView(std::string identifier)
        : Processor(std::move(identifier)),
          size_("resolution", "Resolution", {8, 6}, {1, 1}, {4096, 4096}, "Image size"),
          camera_("eye", "Eye", Camera{}, "The camera"),
          fit_("frame", "Frame", false, "Put the eye 10 units from the target"),
          moving_("busy", "Busy", false, "The camera is moving"),
          tint_("tint", "Tint", 0.5, 0.0, 1.0, "The image's green"),
          image_("image", "The view") {
        addProperty(size_);
        addProperty(camera_);
        addProperty(fit_);
        addProperty(moving_);
        addProperty(tint_);
        addPort(image_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"TestView", "Test View", "Test",
                                        "A view that draws its camera's azimuth "
                                        "(plugin_test_roles)."};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        Camera c = camera_.get();
        if (fit_.get())
            c.from = c.to + 10.0 * glm::normalize(c.from - c.to);
        rendered_ = c;
        const glm::dvec3 d = c.from - c.to;
        double turns = std::atan2(d.y, d.x) / (2.0 * M_PI);
        if (turns < 0.0)
            turns += 1.0;
        auto image = std::make_shared<Image>(size_.get().x, size_.get().y);
        const glm::vec4 pixel(float(turns), float(tint_.get()), moving_.get() ? 1.0f : 0.0f, 1.0f);
        for (auto& p : image->color)
            p = pixel;
        image_.setData(std::move(image));
    }

    Json statistics() const override {
        return rendered_ ? Json{{"eyeDistance", glm::length(rendered_->from - rendered_->to)}}
                         : Json::object();
    }

    // ViewRole
    Processor& processor() override { return *this; }
    IntVec2Property& sizeProperty() override { return size_; }
    CameraProperty& cameraProperty() override { return camera_; }
    BoolProperty& fitProperty() override { return fit_; }
    BoolProperty& movingProperty() override { return moving_; }
    std::optional<Camera> renderedCamera() const override { return rendered_; }

private:
    IntVec2Property size_;
    CameraProperty camera_;
    BoolProperty fit_;
    BoolProperty moving_;
    FloatProperty tint_;
    ImageOutport image_;
    std::optional<Camera> rendered_;
};

// Writes "<width>x<height> <r> <g> <b>" of the image's first pixel to
// <output folder>/<id>[_<frame>]<suffix>.txt.
class TestTextWriter : public Processor, public FrameWriterRole {
public:
    explicit TestTextWriter(std::string identifier)
        : Processor(std::move(identifier)),
          number_("number", "Number", -1, -1, 9999999, "The frame number, -1 for none"),
          tag_("tag", "Tag", "", "Appended to the file name"),
          image_("image", "What to describe") {
        addProperty(number_);
        addProperty(tag_);
        addPort(image_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"TestTextWriter", "Test Text Writer", "Test",
                                        "Writes a line about its image (plugin_test_roles)."};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override {
        const std::string who = "TestTextWriter '" + identifier() + "'";
        const std::string path =
            writerOutputPath(network(), who, identifier(), ".", number_.get(), tag_.get(), ".txt");
        createFoldersFor(path, who);
        const Image& image = *image_.getData();
        const glm::vec4 p = image.color.empty() ? glm::vec4(0.0f) : image.color.front();
        char line[128];
        std::snprintf(line, sizeof line, "%dx%d %.4f %.4f %.4f\n", image.width, image.height,
                      double(p.r), double(p.g), double(p.b));
        writeOutputFile(path, line);
        written_ = path;
    }
    Json statistics() const override {
        return written_.empty() ? Json::object() : Json{{"file", written_}};
    }

    // FrameWriterRole
    Processor& processor() override { return *this; }
    IntProperty& frameProperty() override { return number_; }
    StringProperty& suffixProperty() override { return tag_; }

private:
    IntProperty number_;
    StringProperty tag_;
    ImageInport image_;
    std::string written_;
};

std::shared_ptr<Volume> readTvol(const std::string& path, const std::string& who) {
    const VolumeFileContext context{path, who};
    const std::string text = context.readText();
    TextScanner scanner(text);
    std::string_view token;
    if (!scanner.next(token) || token != "tvol")
        throw context.failAt(1, "expected 'tvol NX NY NZ'");
    glm::ivec3 dims;
    for (int a = 0; a < 3; ++a) {
        double n = 0;
        if (!scanner.next(token) || !parseNumber(token, n) || !(n >= 1 && n <= 4096) ||
            n != std::floor(n))
            throw context.failAt(1, "expected three sizes from 1 to 4096");
        dims[a] = int(n);
    }
    auto volume = std::make_shared<Volume>();
    volume->dimensions = dims;
    volume->fieldName = "tvol";
    const std::uint64_t values = volume->voxelCount();
    checkTextClaim(scanner, values, text.size() - scanner.offset(), context);
    volume->bytes.resize(values * sizeof(float));
    readTextValues(scanner, values, reinterpret_cast<float*>(volume->bytes.data()), context);
    finishVolume(*volume, context);
    return volume;
}

std::shared_ptr<Mesh> readTmesh(const std::string& path, const std::string& who) {
    const VolumeFileContext context{path, who};
    const std::string text = context.readText();
    TextScanner scanner(text);
    std::string_view token;
    double n = 0;
    if (!scanner.next(token) || token != "tmesh" || !scanner.next(token) ||
        !parseNumber(token, n) || !(n >= 1 && n <= 1e6) || n != std::floor(n))
        throw context.failAt(1, "expected 'tmesh N' with N from 1 to 1000000");
    const auto corners = static_cast<std::size_t>(n) * 3;
    checkTextClaim(scanner, corners * 3, text.size() - scanner.offset(), context);
    std::vector<float> values(corners * 3);
    readTextValues(scanner, values.size(), values.data(), context);
    auto mesh = std::make_shared<Mesh>();
    for (std::size_t c = 0; c < corners; ++c)
        mesh->positions.emplace_back(values[3 * c], values[3 * c + 1], values[3 * c + 2]);
    for (std::size_t t = 0; t < corners / 3; ++t)
        mesh->triangles.emplace_back(3 * t, 3 * t + 1, 3 * t + 2);
    mesh->computeNormals();
    return mesh;
}

std::string encodeTmesh(const Mesh& mesh) {
    std::string out = "tmesh " + std::to_string(mesh.triangles.size()) + "\n";
    char number[32];
    for (const glm::uvec3& t : mesh.triangles) {
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 p = mesh.positions[t[k]];
            for (int a = 0; a < 3; ++a) {
                std::snprintf(number, sizeof number, "%.9g", double(p[a]));
                out += std::string(number) + (a < 2 || k < 2 ? " " : "\n");
            }
        }
    }
    return out;
}

void registerRoles(ModuleContext& context) {
    context.registerProcessor<TestView>();
    context.registerProcessor<TestTextWriter>();
    VolumeFormats::add({"Test volume",
                        {".tvol"},
                        "plugin_test_roles' text volumes",
                        [](const std::string& path, const VolumeReadOptions&,
                           const std::string& who, SeriesInfo*) { return readTvol(path, who); }});
    MeshFormats::add({"Test mesh",
                      {".tmesh"},
                      "plugin_test_roles' text triangles",
                      [](const std::string& path, const MeshReadOptions&, const std::string& who,
                         SeriesInfo*) { return readTmesh(path, who); }});
    MeshWriterFormats::add({"Test mesh",
                            {".tmesh"},
                            "plugin_test_roles' text triangles",
                            [](const Mesh& mesh, const std::string&, const std::string&) {
                                return encodeTmesh(mesh);
                            }});
}

}  // namespace
}  // namespace plugin_test_roles

STRATA_MODULE("plugin_test_roles", plugin_test_roles::registerRoles)
