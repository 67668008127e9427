// A program of its own on an installed Strata: loads a shipped workspace from the installed
// share folder (its data found there too), renders it small and headless, reads the image
// back and prints what it saw.   consumer WORKSPACE
#include <exception>
#include <iostream>

#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "hybrid/hybrid_module.h"
#include "ports/image_port.h"
#include "render/abuffer.h"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::cerr << "usage: consumer WORKSPACE\n";
        return 2;
    }
    try {
        strata::ProcessorFactory factory;
        strata::registerHybridModule(factory);
        strata::Network network;
        strata::Workspace::load(network, factory, argv[1]);
        strata::Workspace::applyAssignment(network, "collect.size=[64,48]");
        strata::Processor* compose = network.find("compose");
        compose->outport("image")->setReadOutside(true);
        network.compile({"compose"}).run();
        const auto& image =
            *static_cast<const strata::ImageOutport*>(compose->outport("image"))->getData();
        double sum = 0.0;
        for (const auto& c : image.color)
            sum += c.r + c.g + c.b;
        std::cout << "image " << image.width << "x" << image.height << " mean "
                  << sum / (3.0 * image.color.size()) << " fragments "
                  << compose->statistics()["fragments"] << "\nlayouts:";
        for (const auto& name : strata::ABufferLayouts::names())
            std::cout << " " << name;
        std::cout << "\n";
    } catch (const std::exception& e) {
        std::cerr << "consumer: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
