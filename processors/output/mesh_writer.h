#pragma once

#include "core/processor.h"
#include "ports/mesh_port.h"

namespace strata {

// Saves a mesh (.vtp, .stl or .ply). A relative file name is taken relative to the network's
// output folder; a name leading outside the network's output places is refused, so a
// workspace writes only where its user said (`strata run --output`, `--allow-write`).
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
