#include <gtest/gtest.h>

#include "core/logging.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "hybrid/hybrid_module.h"

namespace strata {
namespace {

// Every registered processor can be created, serialized, loaded back and removed without
// touching OpenGL and without logging an error.
TEST(AllProcessors, CreateSerializeLoadRemove) {
    ScopedLogCapture log;
    ProcessorFactory factory;
    registerHybridModule(factory);
    ASSERT_FALSE(factory.types().empty());
    for (const auto& type : factory.types()) {
        SCOPED_TRACE(type);
        Network network;
        Processor& p = network.add(factory.create(type, "p"));
        EXPECT_EQ(p.info().identifier, type);
        EXPECT_FALSE(p.info().help.empty());
        for (const Property* property : p.properties()) {
            EXPECT_FALSE(property->help().empty()) << property->identifier();
            EXPECT_EQ(property->owner(), &p);
        }
        // Give every numeric, option and bool property a non-default value, so the round trip
        // carries something.
        for (Property* property : p.properties()) {
            const Json d = property->describe();
            if (d.contains("max") && d["max"] != d["default"]) {
                property->setJson(d["max"], property->path());
            } else if (d.contains("options") && d["options"].size() > 1) {
                property->setJson(d["options"].back() == d["default"] ? d["options"].front()
                                                                      : d["options"].back(),
                                  property->path());
            } else if (d["type"] == "bool") {
                property->setJson(!d["default"].get<bool>(), property->path());
            }
        }
        const std::string saved = Workspace::toString(network);
        Network loaded;
        Workspace::loadFromString(loaded, factory, saved, "roundtrip", ".");
        EXPECT_EQ(Workspace::toString(loaded), saved);
        for (const Property* property : loaded.get("p").properties()) {
            EXPECT_EQ(property->toJson(), p.property(property->identifier())->toJson());
        }
        loaded.remove("p");
        EXPECT_TRUE(loaded.processors().empty());
    }
    EXPECT_EQ(log.count(LogLevel::Error), 0);
}

TEST(AllProcessors, PortNamesFollowTheConventions) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    const auto collector = factory.create("FragmentCollector", "c");
    ASSERT_NE(collector->inport("meshes"), nullptr);
    EXPECT_TRUE(collector->inport("meshes")->isMulti());
    ASSERT_NE(collector->inport("append"), nullptr);
    EXPECT_TRUE(collector->inport("append")->isOptional());
    EXPECT_NE(collector->outport("fragments"), nullptr);
    const auto compositor = factory.create("HybridCompositor", "h");
    EXPECT_NE(compositor->inport("fragments"), nullptr);
    EXPECT_NE(compositor->outport("image"), nullptr);
    EXPECT_NE(compositor->outport("depthComplexity"), nullptr);
    EXPECT_NE(factory.create("ImageWriter", "w")->inport("image"), nullptr);
    EXPECT_NE(factory.create("MeshSource", "m")->outport("mesh"), nullptr);
    EXPECT_NE(factory.create("VolumeSource", "v")->outport("volume"), nullptr);
    const auto look = factory.create("MeshAppearance", "l");
    EXPECT_NE(look->inport("input"), nullptr);
    EXPECT_NE(look->outport("output"), nullptr);
}

}  // namespace
}  // namespace strata
