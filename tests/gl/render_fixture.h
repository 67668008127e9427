#pragma once
// Helpers for rendering tests: feed meshes made in code into a network and keep the images.

#include "core/network.h"
#include "core/processor.h"
#include "ports/image_port.h"
#include "ports/mesh_port.h"
#include "ports/volume_port.h"

namespace strata::test {

// Feeds a mesh made in code into a network.
class MeshInput : public Processor {
public:
    explicit MeshInput(std::string id) : Processor(std::move(id)), mesh_("mesh") { addPort(mesh_); }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"MeshInput", "Mesh Input", "Test", "A mesh from code"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void set(std::shared_ptr<const Mesh> mesh) {
        pending_ = std::move(mesh);
        invalidate(InvalidationLevel::Output);
    }
    void process() override { mesh_.setData(pending_); }

private:
    MeshOutport mesh_;
    std::shared_ptr<const Mesh> pending_;
};

// Feeds a volume made in code into a network.
class VolumeInput : public Processor {
public:
    explicit VolumeInput(std::string id) : Processor(std::move(id)), volume_("volume") {
        addPort(volume_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"VolumeInput", "Volume Input", "Test",
                                        "A volume from code"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void set(std::shared_ptr<const Volume> volume) {
        pending_ = std::move(volume);
        invalidate(InvalidationLevel::Output);
    }
    void process() override { volume_.setData(pending_); }

private:
    VolumeOutport volume_;
    std::shared_ptr<const Volume> pending_;
};

// Captures the compositor's image.
class ImageCapture : public Processor {
public:
    explicit ImageCapture(std::string id) : Processor(std::move(id)), image_("image") {
        addPort(image_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{"ImageCapture", "Image Capture", "Test", "Keeps the image"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override { image = image_.getData(); }
    std::shared_ptr<const Image> image;

private:
    ImageInport image_;
};

inline std::shared_ptr<Mesh> quad(double halfSize, double z, glm::vec3 color) {
    auto mesh = std::make_shared<Mesh>();
    const float h = static_cast<float>(halfSize), fz = static_cast<float>(z);
    mesh->positions = {{-h, -h, fz}, {h, -h, fz}, {h, h, fz}, {-h, h, fz}};
    mesh->normals.assign(4, glm::vec3(0, 0, 1));
    mesh->triangles = {{0, 1, 2}, {0, 2, 3}};
    mesh->color = color;
    return mesh;
}

}  // namespace strata::test
