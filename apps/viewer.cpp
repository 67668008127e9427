#include "viewer.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

#include "core/error.h"
#include "core/json_format.h"
#include "core/network.h"
#include "core/output_file.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "data/data_properties.h"
#include "data/roles.h"
#include "gl/context.h"
#include "gl/objects.h"
#include "gl/shader.h"
#include "io/image_io.h"
#include "io/srgb.h"
#include "ports/fragment_list_port.h"
#include "ports/image_port.h"

namespace strata::cli {
namespace {

class Viewer {
public:
    Viewer(const ViewOptions& options, const ProcessorFactory& factory) : options_(options) {
        Workspace::load(network_, factory, options.workspace);
        // The first view (its camera is the one moved) and the first renderer of a composited
        // image (what the window shows): the shipped FragmentCollector and HybridCompositor, or
        // a plugin's processors with the same roles (data/roles.h).
        const auto views = processorsWithRole<ViewRole>(network_);
        const auto renderers = processorsWithRole<BrickCompositorRole>(network_);
        if (views.empty() || renderers.empty()) {
            throw Error(options.workspace +
                        ": strata view needs a view and an image to show (a FragmentCollector "
                        "and a HybridCompositor)");
        }
        view_ = views.front();
        renderer_ = renderers.front();
        if (!options.size.empty()) {
            static const std::regex pattern(R"((\d{1,5})x(\d{1,5}))");
            std::smatch m;
            if (!std::regex_match(options.size, m, pattern)) {
                throw UsageError("--size '" + options.size + "': expected WIDTHxHEIGHT");
            }
            view_->sizeProperty().setJson(Json::array({std::stoi(m[1]), std::stoi(m[2])}),
                                          "--size");
        }
        camera_ = &view_->cameraProperty();
        width_ = view_->sizeProperty().get().x;
        height_ = view_->sizeProperty().get().y;

        gl::Context::setShared(
            gl::Context::createWindow(width_, height_, "Strata", !options.hidden));
        window_ = gl::Context::shared().window();
        glfwSetWindowUserPointer(window_, this);
        glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
            if (action != GLFW_RELEASE)
                static_cast<Viewer*>(glfwGetWindowUserPointer(w))->key(key, mods);
        });
        glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
            static_cast<Viewer*>(glfwGetWindowUserPointer(w))->drag(x, y);
        });
        glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int, int action, int) {
            // The camera stops when the buttons are released: render a complete frame.
            if (action == GLFW_RELEASE)
                static_cast<Viewer*>(glfwGetWindowUserPointer(w))->setMoving(false);
        });
        glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
            static_cast<Viewer*>(glfwGetWindowUserPointer(w))->zoom(std::pow(1.0 / 0.9, dy));
        });
        display_ = gl::Program::graphics("util/fullscreen.vert", "util/display.frag");
        plan_ = std::make_unique<ExecutionPlan>(
            network_.compile({renderer_->processor().identifier()}));
        // A collector that fits hands its fitted camera to the viewer once; interaction then
        // moves that camera (a fit on every frame would undo each zoom).
        if (view_->fitProperty().get())
            fitCamera();
    }

    int run() {
        if (!options_.script.empty())
            return runScript();
        while (!glfwWindowShouldClose(window_)) {
            frame();
            glfwWaitEventsTimeout(0.05);
        }
        return 0;
    }

private:
    void frame() {
        // The image is drawn from the compositor's texture, without a download; the depth
        // complexity (a CPU ramp of the counts) is downloaded only while it is shown.
        OutportBase* complexityPort = renderer_->complexityOutport();
        if (!complexityPort)
            showComplexity_ = false;
        if (complexityPort && complexityPort->isRead() != showComplexity_) {
            complexityPort->setReadOutside(showComplexity_);
            if (showComplexity_)
                renderer_->processor().invalidate(InvalidationLevel::Output);
        }
        if (!view_->processor().isValid() || !renderer_->processor().isValid() || !shown_) {
            const auto start = std::chrono::steady_clock::now();
            plan_->run();
            frameMs_ =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
        }
        const auto* port =
            showComplexity_ ? renderer_->complexityOutport() : &renderer_->imageOutport();
        const Image& image = *port->getData();
        const gl::Texture2D* shown = image.texture.get();
        if (!image.hasPixels() && !shown)
            throw Error("strata view: the compositor's output has neither pixels nor a texture");
        if (image.hasPixels()) {
            if (!texture_ || texture_->width() != image.width || texture_->height() != image.height)
                texture_ = std::make_unique<gl::Texture2D>(image.width, image.height, GL_RGBA32F);
            texture_->upload(GL_RGBA, GL_FLOAT, image.color.data());
            shown = texture_.get();
        }
        gl::Framebuffer::bindDefault();
        int fbWidth = 0, fbHeight = 0;
        glfwGetFramebufferSize(window_, &fbWidth, &fbHeight);
        glViewport(0, 0, fbWidth, fbHeight);
        glDisable(GL_DEPTH_TEST);
        shown->bindTexture(0);
        display_.use();
        // Image rows run top down, a GL texture's bottom up.
        display_.set("flipRows", image.hasPixels() ? 1 : 0);
        gl::VertexArray empty;
        empty.bind();
        glDrawArrays(GL_TRIANGLES, 0, 3);
        if (!pendingScreenshot_.empty()) {
            screenshot(pendingScreenshot_);
            pendingScreenshot_.clear();
        }
        gl::Context::shared().swapBuffers();
        shown_ = true;
        char title[256];
        // The layout and early discarding are the FragmentCollector's; another view may lack
        // them.
        const Property* discard = view_->processor().findProperty("earlyDiscard");
        const bool efd = discard && discard->toJson() == Json(true);
        const Property* layout = view_->processor().findProperty("layout");
        const std::string layoutName =
            layout && layout->toJson().is_string() ? layout->toJson().get<std::string>() : "";
        std::snprintf(title, sizeof title, "Strata — %s — %.1f ms (%.1f fps) — %s%s%s",
                      std::filesystem::path(options_.workspace).filename().c_str(), frameMs_,
                      frameMs_ > 0 ? 1000.0 / frameMs_ : 0.0, layoutName.c_str(),
                      efd ? " — early discard" : "", showComplexity_ ? " — depth complexity" : "");
        glfwSetWindowTitle(window_, title);
    }

    void orbit(double azimuth, double elevation) {
        Camera c = camera_->get();
        c.orbit(azimuth, elevation);
        camera_->set(c);
    }
    // The camera that frames every input from the current view direction (the collector's fit),
    // made the viewer's camera with fit off again.
    void fitCamera() {
        BoolProperty& fit = view_->fitProperty();
        fit.set(true);
        network_.compile({view_->processor().identifier()}).run();
        const std::optional<Camera> fitted = view_->renderedCamera();
        fit.set(false);
        if (fitted)
            camera_->set(*fitted);
    }

    // Writes the current camera into the workspace file: the collector's camera replaced, its
    // fit removed (the camera is now chosen); everything else as it was in the file.
    void writeCamera() {
        std::ifstream in(options_.workspace);
        const std::string text((std::istreambuf_iterator<char>(in)),
                               std::istreambuf_iterator<char>());
        Json j = parseJsonDocument(text, options_.workspace);
        for (Json& entry : j["processors"]) {
            if (entry.value("id", "") != view_->processor().identifier())
                continue;
            Json& properties = entry["properties"];
            properties.erase("fit");
            properties["camera"] = PropertyTraits<Camera>::toJson(camera_->get());
        }
        writeOutputFile(options_.workspace, formatJson(j));
        std::printf("wrote the camera into %s\n", options_.workspace.c_str());
    }

    void zoom(double factor) {
        Camera c = camera_->get();
        c.zoom(factor);
        camera_->set(c);
    }
    void pan(double dx, double dy) {
        Camera c = camera_->get();
        c.pan(dx, dy);
        camera_->set(c);
    }

    void drag(double x, double y) {
        const double dx = x - lastX_, dy = y - lastY_;
        lastX_ = x;
        lastY_ = y;
        const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
        const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                           glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
        const bool shift = glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
        if (left || right)
            setMoving(true);
        if (left && !shift)
            orbit(-dx * 0.4, -dy * 0.4);
        if (right || (left && shift))
            pan(-dx / height_, dy / height_);
    }

    // Early fragment discarding applies only while the camera moves.
    void setMoving(bool moving) { view_->movingProperty().set(moving); }
    void toggleEarlyDiscard() {
        if (Property* p = view_->processor().findProperty("earlyDiscard");
            p && p->typeName() == "bool")
            p->setJson(!p->toJson().get<bool>(), "earlyDiscard");
    }

    void key(int key, int mods) {
        switch (key) {
            case GLFW_KEY_LEFT:
                orbit(-5, 0);
                break;
            case GLFW_KEY_RIGHT:
                orbit(5, 0);
                break;
            case GLFW_KEY_UP:
                orbit(0, 5);
                break;
            case GLFW_KEY_DOWN:
                orbit(0, -5);
                break;
            case GLFW_KEY_EQUAL:
            case GLFW_KEY_KP_ADD:
                zoom(1.0 / 0.9);
                break;
            case GLFW_KEY_MINUS:
            case GLFW_KEY_KP_SUBTRACT:
                zoom(0.9);
                break;
            case GLFW_KEY_R:
                fitCamera();
                break;
            case GLFW_KEY_W:
                writeCamera();
                break;
            case GLFW_KEY_C:
                showComplexity_ = !showComplexity_;
                break;
            case GLFW_KEY_L:
                nextLayout();
                break;
            case GLFW_KEY_E:
                toggleEarlyDiscard();
                break;
            case GLFW_KEY_S:
                pendingScreenshot_ = "strata_screenshot_" + std::to_string(screenshots_++) + ".png";
                break;
            case GLFW_KEY_Q:
            case GLFW_KEY_ESCAPE:
                glfwSetWindowShouldClose(window_, GLFW_TRUE);
                break;
            default:
                break;
        }
        (void)mods;
    }

    void nextLayout() {
        auto* layout = dynamic_cast<OptionProperty*>(view_->processor().findProperty("layout"));
        if (!layout)
            return;
        const auto& options = layout->options();
        const auto it = std::find(options.begin(), options.end(), layout->get());
        layout->set(it + 1 == options.end() ? options.front() : *(it + 1));
    }

    // What the window shows: the back buffer just drawn, read before the swap (front buffers
    // cannot be read back on every platform).
    void screenshot(const std::string& path) {
        int w = 0, h = 0;
        glfwGetFramebufferSize(window_, &w, &h);
        std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w) * h * 4);
        gl::Framebuffer::bindDefault();
        glReadBuffer(GL_BACK);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
        Image image(w, h);
        for (int y = 0; y < h; ++y) {
            for (int x = 0; x < w; ++x) {
                const std::uint8_t* p = &pixels[(static_cast<std::size_t>(h - 1 - y) * w + x) * 4];
                image.at(x, y) = glm::vec4(srgbToLinear(p[0] / 255.0f), srgbToLinear(p[1] / 255.0f),
                                           srgbToLinear(p[2] / 255.0f), 1.0f);
            }
        }
        writeImage(image, path, ImageFormat::Png, "strata view");
        std::printf("wrote %s\n", path.c_str());
    }

    // A JSON list of steps, one frame each (docs/workspaces.md documents every field):
    // {"orbit": [azimuth, elevation]}, {"zoom": f} (f > 1 zooms in),
    // {"pan": [dx, dy]}, {"key": "c"}, {"screenshot": "file.png"}, {"frames": n}.
    int runScript() {
        std::ifstream in(options_.script);
        if (!in)
            throw Error(options_.script + ": cannot open viewer script");
        Json steps = Json::parse(in, nullptr, false);
        if (steps.is_discarded() || !steps.is_array()) {
            throw Error(options_.script + ": expected a JSON array of steps");
        }
        frame();
        for (std::size_t i = 0; i < steps.size(); ++i) {
            const Json& step = steps[i];
            const std::string at = options_.script + ": [" + std::to_string(i) + "]";
            if (!step.is_object() || step.size() != 1)
                throw Error(at + ": expected an object with one key");
            const std::string what = step.begin().key();
            const Json& value = step.begin().value();
            if (what == "orbit") {
                const auto v = PropertyTraits<glm::dvec2>::fromJson(value, at + ".orbit");
                orbit(v.x, v.y);
            } else if (what == "zoom") {
                zoom(PropertyTraits<double>::fromJson(value, at + ".zoom"));
            } else if (what == "pan") {
                const auto v = PropertyTraits<glm::dvec2>::fromJson(value, at + ".pan");
                pan(v.x, v.y);
            } else if (what == "key") {
                const std::string k = PropertyTraits<std::string>::fromJson(value, at + ".key");
                if (k == "c")
                    showComplexity_ = !showComplexity_;
                else if (k == "l")
                    nextLayout();
                else if (k == "r")
                    fitCamera();
                else if (k == "w")
                    writeCamera();
                else if (k == "e")
                    toggleEarlyDiscard();
                else
                    throw Error(at + ".key: '" + k + "' is not one of c, e, l, r, w");
            } else if (what == "screenshot") {
                pendingScreenshot_ =
                    PropertyTraits<std::string>::fromJson(value, at + ".screenshot");
                frame();
                continue;
            } else if (what == "moving") {
                setMoving(PropertyTraits<bool>::fromJson(value, at + ".moving"));
            } else if (what == "frames") {
                const int n = PropertyTraits<int>::fromJson(value, at + ".frames");
                for (int f = 1; f < n; ++f) {
                    view_->processor().invalidate(InvalidationLevel::Output);
                    frame();
                    std::printf("frame %.1f ms\n", frameMs_);
                }
            } else {
                throw Error(at + ": unknown step '" + what +
                            "' (steps: orbit, zoom, pan, key, moving, screenshot, frames)");
            }
            glfwPollEvents();
            frame();
            // Camera steps report the frame they cost (bench/viewer_fps.sh reads these lines).
            if (what == "orbit" || what == "zoom" || what == "pan")
                std::printf("frame %.1f ms\n", frameMs_);
        }
        return 0;
    }

    ViewOptions options_;
    Network network_;
    ViewRole* view_ = nullptr;
    BrickCompositorRole* renderer_ = nullptr;
    CameraProperty* camera_ = nullptr;
    std::unique_ptr<ExecutionPlan> plan_;
    GLFWwindow* window_ = nullptr;
    gl::Program display_;
    std::unique_ptr<gl::Texture2D> texture_;
    int width_ = 0, height_ = 0;
    double lastX_ = 0, lastY_ = 0;
    double frameMs_ = 0;
    bool showComplexity_ = false;
    bool shown_ = false;
    int screenshots_ = 0;
    std::string pendingScreenshot_;  // taken by the next frame, before its swap
};

}  // namespace

int view(const ProcessorFactory& factory, const ViewOptions& options) {
    if (!std::filesystem::is_regular_file(options.workspace)) {
        throw Error(options.workspace + ": workspace file not found");
    }
    int code = 0;
    {
        Viewer viewer(options, factory);
        code = viewer.run();
    }
    // The window context goes with the viewer's GL objects released first.
    gl::Context::setShared(nullptr);
    return code;
}

}  // namespace strata::cli
