// SharedVector (data/shared_vector.h): copies share their elements until one changes, and a
// change never shows in another copy. Volume voxels and Mesh arrays are held in it, so that the
// appearance processors pass their input on without a second copy of the data (issue 26: on the
// 640^3 ball those copies were a quarter of one process's peak).

#include <gtest/gtest.h>

#include <numeric>
#include <utility>
#include <vector>

#include "core/execution_plan.h"
#include "core/limits.h"
#include "core/network.h"
#include "data/shared_vector.h"
#include "gl/render_fixture.h"
#include "processors/mesh/mesh_appearance.h"
#include "processors/volume/volume_appearance.h"

namespace strata {
namespace {

TEST(SharedVector, CopiesShareUntilOneChanges) {
    SharedVector<int> a(std::vector<int>{1, 2, 3});
    const SharedVector<int> b = a;
    EXPECT_TRUE(a.sharesWith(b));
    EXPECT_EQ(b.data(), std::as_const(a).data());  // reading copies nothing

    a[1] = 20;  // the write makes a's elements its own
    EXPECT_FALSE(a.sharesWith(b));
    EXPECT_EQ(a, (std::vector<int>{1, 20, 3}));
    EXPECT_EQ(b, (std::vector<int>{1, 2, 3}));

    SharedVector<int> c = b;
    c.push_back(4);
    c.resize(6, 7);
    EXPECT_EQ(c, (std::vector<int>{1, 2, 3, 4, 7, 7}));
    EXPECT_EQ(b.size(), 3u);

    SharedVector<int> d = b;
    d.clear();  // forgets its elements, the copy keeps them
    EXPECT_TRUE(d.empty());
    EXPECT_EQ(b.size(), 3u);
    d.assign(b.begin(), b.end());
    EXPECT_EQ(d, b);
    EXPECT_FALSE(d.sharesWith(b));

    SharedVector<int> e = b;
    for (int& x : e)  // non-const iteration owns first
        x *= 2;
    EXPECT_EQ(e, (std::vector<int>{2, 4, 6}));
    EXPECT_EQ(b, (std::vector<int>{1, 2, 3}));
    e.erase(e.begin(), e.begin() + 1);
    e.insert(e.end(), b.begin(), b.end());
    EXPECT_EQ(e, (std::vector<int>{4, 6, 1, 2, 3}));
    // Places taken through the const members while the elements are shared: the write owns
    // first and keeps them.
    SharedVector<int> f = b;
    f.insert(std::as_const(f).begin() + 1, b.begin(), b.begin() + 1);
    EXPECT_EQ(f, (std::vector<int>{1, 1, 2, 3}));
    SharedVector<int> g = b;
    g.erase(std::as_const(g).begin() + 1, std::as_const(g).end());
    EXPECT_EQ(g, (std::vector<int>{1}));
    EXPECT_EQ(b, (std::vector<int>{1, 2, 3}));

    // As a vector for code that reads one: no copy.
    const std::vector<int>& view = b;
    EXPECT_EQ(view.data(), b.data());
    EXPECT_EQ(std::accumulate(view.begin(), view.end(), 0), 6);

    const SharedVector<int> none;
    EXPECT_TRUE(none.empty());
    EXPECT_EQ(none.begin(), none.end());
    EXPECT_TRUE(none.vector().empty());
    SharedVector<int> grown = none;
    grown.emplace_back(5);
    EXPECT_EQ(grown, (std::vector<int>{5}));
    EXPECT_TRUE(none.empty());
}

// The appearance processors pass the data on without copying it: a restyled volume's voxels and
// a restyled mesh's geometry are the input's.
TEST(SharedVector, AppearancesShareTheirInputsData) {
    Network network;
    auto& volumeIn = network.emplace<test::VolumeInput>("volume");
    auto& meshIn = network.emplace<test::MeshInput>("mesh");
    auto& volumeLook = network.add(std::make_unique<VolumeAppearance>("volumeLook"));
    auto& meshLook = network.add(std::make_unique<MeshAppearance>("meshLook"));
    network.connect("volume.volume", "volumeLook.input");
    network.connect("mesh.mesh", "meshLook.input");

    auto volume = std::make_shared<Volume>();
    volume->dimensions = {4, 4, 4};
    volume->format = VoxelFormat::UInt8;
    volume->bytes = std::vector<std::uint8_t>(64, 7);
    volume->valueRange = {7.0, 7.0};
    volumeIn.set(volume);
    auto mesh = std::make_shared<Mesh>();
    mesh->positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh->normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    mesh->triangles = {{0, 1, 2}};
    meshIn.set(mesh);
    network.compile({"volumeLook", "meshLook"}).run();

    const auto styled =
        static_cast<const Outport<Volume>*>(volumeLook.outport("output"))->getData();
    ASSERT_TRUE(styled && styled->style);
    EXPECT_TRUE(styled->bytes.sharesWith(volume->bytes));
    const auto looked = static_cast<const Outport<Mesh>*>(meshLook.outport("output"))->getData();
    ASSERT_TRUE(looked);
    EXPECT_TRUE(looked->positions.sharesWith(mesh->positions));
    EXPECT_TRUE(looked->normals.sharesWith(mesh->normals));
    EXPECT_TRUE(looked->triangles.sharesWith(mesh->triangles));
}

// Every processor's record says what the process holds after it and its peak so far.
TEST(RunStatistics, RecordResidentMemoryPerProcessor) {
    Network network;
    auto& meshIn = network.emplace<test::MeshInput>("mesh");
    network.add(std::make_unique<MeshAppearance>("meshLook"));
    network.connect("mesh.mesh", "meshLook.input");
    auto mesh = std::make_shared<Mesh>();
    mesh->positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    mesh->normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    mesh->triangles = {{0, 1, 2}};
    meshIn.set(mesh);
    const RunStatistics stats = network.compile({"meshLook"}).run();
    ASSERT_FALSE(stats.ran.empty());
    for (const ProcessorRunRecord& r : stats.ran) {
        EXPECT_GT(r.residentBytes, 1000000u) << r.identifier;  // a process holds megabytes
        EXPECT_GE(r.peakResidentBytes, r.residentBytes) << r.identifier;
        EXPECT_LE(r.peakResidentBytes, peakResidentBytes());
    }
    const Json j = stats.toJson();
    EXPECT_EQ(j["ran"][0]["residentBytes"].get<std::uint64_t>(), stats.ran[0].residentBytes);
}

}  // namespace
}  // namespace strata
