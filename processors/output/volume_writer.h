#pragma once

#include "core/processor.h"
#include "ports/volume_port.h"

namespace strata {

// Saves a volume (.vti, .dx or .nrrd; io/volume_writer.h) so that any volume of a network —
// a potential, a LIC, noise, a derived scalar — can be checked in ParaView or APBS's tools and
// read back by VolumeSource. A relative file name is taken relative to the network's output
// folder; a name leading outside the network's output places is refused.
class VolumeWriter : public Processor {
public:
    explicit VolumeWriter(std::string identifier);

    static const ProcessorInfo& processorInfo();
    const ProcessorInfo& info() const override { return processorInfo(); }
    void process() override;
    Json statistics() const override;

private:
    StringProperty file_;
    VolumeInport volume_;
    std::string written_;
};

}  // namespace strata
