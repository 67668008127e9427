#pragma once
// Helpers for rendering tests: feed meshes made in code into a network and keep the images.

#include "core/network.h"
#include "core/processor.h"
#include "ports/image_port.h"
#include "ports/mesh_port.h"
#include "ports/molecule_port.h"
#include "ports/volume_port.h"

namespace strata::test {

// Feeds data made in code (a mesh, a volume, a molecule) into a network through an outport
// named after it ("mesh", "volume", "molecule").
template <typename Data, typename Outport>
class DataInput : public Processor {
public:
    explicit DataInput(std::string id) : Processor(std::move(id)), port_(portName()) {
        addPort(port_);
    }
    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{name() + "Input", name() + " Input", "Test",
                                        "A " + portName() + " from code"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }
    void set(std::shared_ptr<const Data> data) {
        pending_ = std::move(data);
        invalidate(InvalidationLevel::Output);
    }
    void process() override { port_.setData(pending_); }

private:
    static std::string name() { return std::string(Data::kDataTypeName); }
    static std::string portName() {
        std::string n = name();
        n[0] = static_cast<char>(n[0] - 'A' + 'a');
        return n;
    }
    Outport port_;
    std::shared_ptr<const Data> pending_;
};

using MeshInput = DataInput<Mesh, MeshOutport>;
using VolumeInput = DataInput<Volume, VolumeOutport>;
using MoleculeInput = DataInput<Molecule, MoleculeOutport>;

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
