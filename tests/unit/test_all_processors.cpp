#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/logging.h"
#include "core/network.h"
#include "core/processor_factory.h"
#include "core/workspace.h"
#include "gl/render_fixture.h"
#include "hybrid/hybrid_module.h"
#include "processors/geometry/bounding_box_mesh.h"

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

// BoundingBoxMesh against the geometry it draws (issue 30): the 12 edges of an oriented,
// anisotropic volume's world box as 12 beams of 6 outward faces, every vertex within the beam's
// half width of one of the box's edges (times the square root of 3: a beam's corner, which
// reaches half a width past the edge's end so that beams meet), and every edge's two ends
// reached by a beam.
TEST(BoundingBoxMesh, TheBeamsLieOnTheWorldBoxEdges) {
    Network network;
    auto& input = network.emplace<test::VolumeInput>("volume");
    auto& box = network.add(std::make_unique<BoundingBoxMesh>("box"));
    network.connect("volume.volume", "box.volume");
    auto volume = std::make_shared<Volume>();
    volume->dimensions = {5, 4, 3};
    volume->spacing = {2.0, 1.0, 0.5};
    volume->origin = {10.0, 20.0, 30.0};
    volume->orientation = glm::dmat3(
        glm::rotate(glm::dmat4(1.0), glm::radians(30.0), glm::normalize(glm::dvec3(1, 1, 0))));
    volume->bytes.resize(volume->voxelCount() * sizeof(float));
    input.set(volume);
    network.compile({"box"}).run();
    const auto mesh = static_cast<const Outport<Mesh>*>(box.outport("mesh"))->getData();
    ASSERT_TRUE(mesh);
    ASSERT_EQ(mesh->positions.size(), 12u * 6u * 4u);
    ASSERT_EQ(mesh->triangles.size(), 12u * 6u * 2u);
    mesh->validate("test");

    const glm::dvec3 extent = glm::dvec3(4.0, 3.0, 2.0) * volume->spacing;  // (dims - 1) spacing
    const double half = 0.5 * 0.005 * glm::length(extent);                  // thickness default
    const auto world = [&](glm::dvec3 local) {
        return volume->origin + volume->orientation * local;
    };
    std::vector<std::pair<glm::dvec3, glm::dvec3>> edges;
    for (int axis = 0; axis < 3; ++axis) {
        for (int corner = 0; corner < 4; ++corner) {
            glm::dvec3 a(0.0);
            a[(axis + 1) % 3] = (corner & 1) ? extent[(axis + 1) % 3] : 0.0;
            a[(axis + 2) % 3] = (corner & 2) ? extent[(axis + 2) % 3] : 0.0;
            glm::dvec3 b = a;
            b[axis] = extent[axis];
            edges.emplace_back(world(a), world(b));
        }
    }
    const auto distance = [](glm::dvec3 p, glm::dvec3 a, glm::dvec3 b) {
        const double t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0, 1.0);
        return glm::length(p - (a + t * (b - a)));
    };
    for (const glm::vec3& p : mesh->positions) {
        double nearest = 1e30;
        for (const auto& [a, b] : edges)
            nearest = std::min(nearest, distance(glm::dvec3(p), a, b));
        // Half a width off the edge, and half a width past its ends (so that beams meet).
        EXPECT_LT(nearest, half * std::sqrt(3.0) + 1e-4) << p.x << ", " << p.y << ", " << p.z;
    }
    for (const auto& [a, b] : edges) {
        for (const glm::dvec3& end : {a, b}) {
            double nearest = 1e30;
            for (const glm::vec3& p : mesh->positions)
                nearest = std::min(nearest, glm::length(glm::dvec3(p) - end));
            EXPECT_LT(nearest, half * std::sqrt(3.0) + 1e-4);  // a beam's corner at the end
        }
    }
    // Outward faces: each face's normal points away from its beam's centre.
    for (std::size_t beam = 0; beam < 12; ++beam) {
        glm::dvec3 centre(0.0);
        for (std::size_t v = beam * 24; v < beam * 24 + 24; ++v)
            centre += glm::dvec3(mesh->positions[v]) / 24.0;
        for (std::size_t face = 0; face < 6; ++face) {
            const std::size_t v = beam * 24 + face * 4;
            glm::dvec3 faceCentre(0.0);
            for (std::size_t k = 0; k < 4; ++k)
                faceCentre += glm::dvec3(mesh->positions[v + k]) / 4.0;
            EXPECT_GT(glm::dot(glm::dvec3(mesh->normals[v]), faceCentre - centre), 0.0);
            // The winding agrees with the normal.
            const auto& t = mesh->triangles[beam * 12 + face * 2];
            const glm::dvec3 p0(mesh->positions[t.x]), p1(mesh->positions[t.y]),
                p2(mesh->positions[t.z]);
            EXPECT_GT(glm::dot(glm::cross(p1 - p0, p2 - p0), glm::dvec3(mesh->normals[v])), 0.0);
        }
    }
}

}  // namespace
}  // namespace strata
