#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"

namespace strata {

// Saves a mesh (.vtp, .stl or .ply). A relative file name is taken relative to the workspace's
// folder, so a workspace can write next to its data.
class MeshWriter : public Processor {
public:
    explicit MeshWriter(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    StringProperty file_;
    MeshInport mesh_;
    std::string written_;
};

}  // namespace strata
