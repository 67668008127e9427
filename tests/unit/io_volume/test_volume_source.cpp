// readVolume's dispatch by extension and VolumeSource reading the new formats.

#include "io/volume_reader.h"

#include <gtest/gtest.h>

#include "core/network.h"
#include "io_test_support.h"
#include "processors/sources/volume_source.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;
using test::writeText;

// The registry refuses what would make two readers claim a file, or a format that could not
// be chosen; a refused format adds nothing (the extension list is unchanged).
TEST(VolumeFormats, RefusesTakenNamesAndExtensionsAndFormatsWithoutAReader) {
    const auto before = volumeExtensions();
    const auto read = [](const std::string&, const VolumeReadOptions&, const std::string&,
                         SeriesInfo*) -> std::shared_ptr<Volume> { return nullptr; };
    EXPECT_EQ(errorMessage([&] {
                  VolumeFormats::add({"NRRD", {".nrrd2"}, "", read});
              }),
              "volume format 'NRRD' is registered already");
    EXPECT_EQ(errorMessage([&] {
                  VolumeFormats::add({"Other", {".NHDR"}, "", read});
              }),
              "volume format 'Other': extension '.nhdr' is read by 'NRRD' already");
    EXPECT_EQ(errorMessage([&] {
                  VolumeFormats::add({"Other", {"raw"}, "", read});
              }),
              "volume format 'Other': extension 'raw' must start with a dot");
    EXPECT_EQ(errorMessage([&] {
                  VolumeFormats::add({"Other", {".raw"}, "", nullptr});
              }),
              "volume format: a format needs a name, extensions and a reader");
    EXPECT_EQ(errorMessage([&] {
                  VolumeFormats::add({"Other", {}, "", read});
              }),
              "volume format: a format needs a name, extensions and a reader");
    EXPECT_EQ(volumeExtensions(), before);
    ASSERT_TRUE(VolumeFormats::forExtension(".SLC"));
    EXPECT_EQ(VolumeFormats::forExtension(".SLC")->name, "SLC");
    EXPECT_FALSE(VolumeFormats::forExtension(".raw"));
}

TEST(ReadVolume, UnsupportedExtensionListsEveryFormat) {
    TempDir dir;
    writeText(dir.file("v.raw"), "x");
    EXPECT_EQ(
        errorMessage([&] { readVolume(dir.file("v.raw"), ""); }),
        "VolumeSource: '" + dir.file("v.raw") +
            "': unsupported file type '.raw' (supported: .vtk, .vti, .mha, .mhd, .vtu, .pvtu, "
            ".vtr, .pvtr, .vts, .pvts, .pvti, .pvtp, .vtm, .pvd, .dx, .cube, "
            ".nrrd, .nhdr, .slc)");
    EXPECT_EQ(errorMessage([&] { readVolume(dir.file("none.cube"), ""); }),
              "VolumeSource: '" + dir.file("none.cube") + "': file not found");
}

TEST(ReadVolume, DispatchesByExtension) {
    TempDir dir;
    writeText(dir.file("a.NRRD"),
              "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 2\n"
              "encoding: text\n\n7 9\n");
    const auto nrrd = readVolume(dir.file("a.NRRD"), "");
    EXPECT_EQ(nrrd->value(0, 0, 1), 9.0);
    writeText(dir.file("b.cube"), "c\nc\n0 0 0 0\n1 1 0 0\n1 0 1 0\n2 0 0 1\n3.5 4.5\n");
    EXPECT_EQ(readVolume(dir.file("b.cube"), "")->value(0, 0, 1), 4.5);
}

TEST(VolumeSource, ReadsTheProjectsPotential) {
    Network network;
    auto& source = network.emplace<VolumeSource>("esp");
    source.property("file")->setJson(std::string(STRATA_PROJECT_DATA_DIR) + "/esp.dx", "file");
    network.compile({"esp"}).run();
    const Json stats = source.statistics();
    EXPECT_EQ(stats["dimensions"], Json::array({57, 52, 26}));
    EXPECT_EQ(stats["components"], 1);
    EXPECT_EQ(stats["nonFiniteVoxels"], 0);
    EXPECT_NEAR(stats["valueRange"][1].get<double>(), 19.5406, 1e-5);
}

}  // namespace
}  // namespace strata
