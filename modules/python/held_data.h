#pragma once

#include <memory>
#include <string>

#include "core/processor.h"
#include "data/mesh.h"
#include "data/molecule.h"
#include "data/volume.h"
#include "ports/mesh_port.h"
#include "ports/molecule_port.h"
#include "ports/volume_port.h"

namespace strata::python {

// A source node whose data a program hands in (a numpy volume, a mesh from arrays, a molecule
// from atom arrays) instead of reading a file. Giving it new data invalidates it, so only the
// processors downstream of it run again. Workspace files cannot hold such data: a network that
// has one is refused by save() with the node's name.
class HeldDataBase : public Processor {
public:
    using Processor::Processor;
};

template <typename T>
struct HeldDataTraits;

template <>
struct HeldDataTraits<Volume> {
    static constexpr const char* kType = "PythonVolume";
    static constexpr const char* kName = "Volume from Python";
    static constexpr const char* kPort = "volume";
};
template <>
struct HeldDataTraits<Mesh> {
    static constexpr const char* kType = "PythonMesh";
    static constexpr const char* kName = "Mesh from Python";
    static constexpr const char* kPort = "mesh";
};
template <>
struct HeldDataTraits<Molecule> {
    static constexpr const char* kType = "PythonMolecule";
    static constexpr const char* kName = "Molecule from Python";
    static constexpr const char* kPort = "molecule";
};

template <typename T>
class HeldData : public HeldDataBase {
public:
    using Traits = HeldDataTraits<T>;

    explicit HeldData(std::string identifier)
        : HeldDataBase(std::move(identifier)),
          port_(Traits::kPort, std::string("The ") + Traits::kPort + " handed in from Python") {
        addPort(port_);
    }

    static const ProcessorInfo& processorInfo() {
        static const ProcessorInfo info{
            Traits::kType, Traits::kName, "Data Input",
            std::string("Outputs the ") + Traits::kPort +
                " a Python program handed in (strata.Network.add_data); not saved in workspaces"};
        return info;
    }
    const ProcessorInfo& info() const override { return processorInfo(); }

    void setData(std::shared_ptr<const T> data) {
        data_ = std::move(data);
        invalidate(InvalidationLevel::Output);
    }
    const std::shared_ptr<const T>& data() const { return data_; }

    void process() override { port_.setData(data_); }

private:
    Outport<T> port_;
    std::shared_ptr<const T> data_;
};

}  // namespace strata::python
