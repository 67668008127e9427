#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

std::vector<std::string> linesOf(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        lines.push_back(line);
    return lines;
}

std::string readText(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

// The shipped workspaces are stored as Strata's own formatter writes them (issue 24), so that the
// editor's save of a one-value change is a one-line diff of the file in git. Loading needs no
// data: files are read when a workspace runs.
TEST(ShippedWorkspaces, AreStoredAsTheFormatterWritesThem) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    int checked = 0;
    const std::filesystem::path root = std::filesystem::path(STRATA_SOURCE_DIR) / "workspaces";
    for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
        if (entry.path().extension() != ".json")
            continue;
        SCOPED_TRACE(entry.path().string());
        Network network;
        Workspace::load(network, factory, entry.path());
        EXPECT_EQ(Workspace::toString(network), readText(entry.path()))
            << "reformat it: load and save it with Strata (strata.Network.load(f).save(f))";
        ++checked;
    }
    EXPECT_GE(checked, 10);
}

TEST(ShippedWorkspaces, AOneValueChangeIsAOneLineDiff) {
    ProcessorFactory factory;
    registerHybridModule(factory);
    const std::filesystem::path file =
        std::filesystem::path(STRATA_SOURCE_DIR) / "workspaces" / "heart.json";
    const struct {
        const char* property;
        Json value;
    } edits[] = {{"vesselLook.opacity", 0.45},
                 {"collect.samples", 8},
                 {"licLook.transferFunction",  // one point of the linked map: the legend follows
                  Json::parse(R"({"range": [0.0, 1.0], "points": [[0.0, 1.0, 1.0, 1.0, 0.0],
                      [0.55, 1.0, 0.9, 0.5, 0.1], [0.7, 1.0, 0.95, 0.6, 0.3],
                      [0.85, 1.0, 1.0, 0.8, 0.8], [1.0, 1.0, 1.0, 0.95, 1.0]]})")}};
    for (const auto& edit : edits) {
        SCOPED_TRACE(edit.property);
        Network network;
        Workspace::load(network, factory, file);
        const std::vector<std::string> before = linesOf(Workspace::toString(network));
        network.property(edit.property).setJson(edit.value, edit.property);
        const std::vector<std::string> after = linesOf(Workspace::toString(network));
        ASSERT_EQ(after.size(), before.size());
        int changed = 0;
        for (std::size_t i = 0; i < before.size(); ++i)
            changed += before[i] != after[i] ? 1 : 0;
        EXPECT_EQ(changed, 1);
    }
}

}  // namespace
}  // namespace strata
