// The SLC reader (io/slc_reader.h): raw and run-length encoded files made here, every voxel
// against what was encoded; the real neghip.slc from ../shared/data (skipped when absent)
// against a decode written independently in Python; and hostile files, each refused with the
// file and what is wrong, before anything larger than the file is allocated.

#include "io/slc_reader.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <numeric>

#include "io/volume_reader.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::TempDir;

constexpr int kNx = 5, kNy = 4, kNz = 3;

std::uint8_t voxel(int i, int j, int k) {
    // Long runs of one value along x in some rows, varied values in others.
    return j % 2 == 0 ? std::uint8_t(10 * k + j) : std::uint8_t(37 * i + 11 * j + 3 * k);
}

std::string header(int compression, const std::string& dims = "5 4 3 8") {
    // A 2 x 1 icon: red, green and blue planes of two bytes each.
    return "11111\n" + dims + "\n0.5 0.25 2.0\n1 6 0\n" + std::to_string(compression) + "\n2 1 X" +
           std::string("\x01\x02\x03\x04\x05\x06", 6);
}

// One slice as runs: repeats where two or more neighbours agree, literals otherwise.
std::string encodeSlice(const std::vector<std::uint8_t>& values) {
    std::string out;
    std::size_t i = 0;
    while (i < values.size()) {
        std::size_t run = 1;
        while (i + run < values.size() && values[i + run] == values[i] && run < 127)
            ++run;
        if (run >= 2) {
            out += char(run);
            out += char(values[i]);
            i += run;
            continue;
        }
        std::size_t literal = 1;
        while (i + literal < values.size() && literal < 127 &&
               !(i + literal + 1 < values.size() && values[i + literal] == values[i + literal + 1]))
            ++literal;
        out += char(0x80 | literal);
        out.append(reinterpret_cast<const char*>(values.data() + i), literal);
        i += literal;
    }
    out += char(0);
    return out;
}

std::vector<std::uint8_t> slice(int k) {
    std::vector<std::uint8_t> values;
    for (int j = 0; j < kNy; ++j)
        for (int i = 0; i < kNx; ++i)
            values.push_back(voxel(i, j, k));
    return values;
}

std::string slcFile(int compression) {
    std::string text = header(compression);
    for (int k = 0; k < kNz; ++k) {
        const std::vector<std::uint8_t> values = slice(k);
        if (compression == 0) {
            text.append(reinterpret_cast<const char*>(values.data()), values.size());
        } else {
            const std::string runs = encodeSlice(values);
            text += std::to_string(runs.size()) + " X" + runs;
        }
    }
    return text;
}

void write(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}

TEST(SlcReader, RawAndRunLengthEncodedReadEveryVoxel) {
    TempDir dir;
    for (int compression : {0, 1}) {
        const std::string path = dir.file("v" + std::to_string(compression) + ".slc");
        write(path, slcFile(compression));
        const auto v = readVolume(path, "");
        ASSERT_EQ(v->dimensions, glm::ivec3(kNx, kNy, kNz));
        EXPECT_EQ(v->spacing, glm::dvec3(0.5, 0.25, 2.0));
        EXPECT_EQ(v->origin, glm::dvec3(0.0));
        EXPECT_EQ(v->format, VoxelFormat::UInt8);
        EXPECT_EQ(v->fieldName, "SLCImage");
        for (int k = 0; k < kNz; ++k)
            for (int j = 0; j < kNy; ++j)
                for (int i = 0; i < kNx; ++i)
                    ASSERT_EQ(v->value(i, j, k), voxel(i, j, k))
                        << "compression " << compression << " voxel " << i << "," << j << "," << k;
    }
    // The encoded slices use both kinds of run.
    const std::string runs = encodeSlice(slice(1));
    EXPECT_NE(runs.find(char(5)), std::string::npos);
    EXPECT_NE(runs.find(char(0x80 | 5)), std::string::npos);
}

TEST(SlcReader, HostileFilesAreRefusedWithWhatIsWrong) {
    TempDir dir;
    const std::string path = dir.file("bad.slc");
    const auto error = [&](const std::string& bytes) {
        write(path, bytes);
        return errorMessage([&] { readVolume(path, ""); });
    };
    const std::string prefix = "VolumeSource: '" + path + "': ";
    EXPECT_EQ(error("12345\n"), prefix + "not an SLC file (the magic number is not 11111)");
    EXPECT_EQ(error("11111\n5 4"),
              prefix + "expected the grid size, got the end of the header at byte 9");
    EXPECT_EQ(error("11111\n5 4 3 16\n"),
              prefix + "only 8-bit SLC volumes are read (as VTK's reader does)");
    EXPECT_EQ(error("11111\n5 4 -3 8\n"),
              prefix + "grid size -3 is not a whole number from 1 to 1048576");
    EXPECT_EQ(error("11111\n5 4 3 8\n0.5 nan 2\n"), prefix + "spacing nan is not positive");
    EXPECT_EQ(error("11111\n5 4 3 8\n1 1 1\n1 6 0\n2\n"),
              prefix + "compression 2 is not a whole number from 0 to 1");
    // A claim the file cannot hold, refused before allocating it.
    EXPECT_NE(error(header(1, "1000000 1000000 1000000 8") + "9 X")
                  .find("header claims 1000000 x 1000000 x 1000000 voxels = "),
              std::string::npos);
    // The icon or a raw slice cut short.
    EXPECT_EQ(error(header(0).substr(0, header(0).size() - 3)),
              prefix + "the file ends in the icon (6 bytes, 3 left)");
    const std::string raw = slcFile(0);
    EXPECT_EQ(error(raw.substr(0, raw.size() - 1)).rfind(prefix + "header claims 5 x 4 x 3", 0),
              0u);
    // Runs: too many values, too few, a literal past the slice, no closing 0, a size past the
    // end of the file.
    const std::string h = header(1);
    EXPECT_EQ(error(h + "3 X" + std::string("\x7f\x01\x00", 3) + std::string(40, 'a')),
              prefix + "slice 0: the runs hold more than the slice's 20 values");
    EXPECT_EQ(error(h + "3 X" + std::string("\x05\x01\x00", 3) + std::string(40, 'a')),
              prefix + "slice 0: the runs hold 5 of the 20 values");
    EXPECT_EQ(error(h + "2 X" + std::string("\x85\x01", 2) + std::string(40, 'a')),
              prefix + "slice 0: a run of literal bytes ends past the slice's data");
    EXPECT_EQ(error(h + "2 X" + std::string("\x14\x01", 2) + std::string(40, 'a')),
              prefix + "slice 0: the runs end without their closing 0");
    EXPECT_EQ(error(h + "500 X" + std::string("\x14\x01\x00", 3) + std::string(40, 'a')),
              prefix + "the file ends in slice 0 (500 bytes, 43 left)");
    EXPECT_EQ(error(h + "3 " + std::string("\x14\x01\x00", 3) + std::string(40, 'a')),
              prefix + "expected 'X' after slice 0's size at byte 48");
}

// neghip.slc (pyvista/vtk-data; ../shared/data/SOURCES.md): 66^3, RLE, a 100 x 100 icon. A
// decode in Python written from the format's description, not from this reader, gives 287496
// voxels summing to 4824177, 121586 of them non-zero, the largest 255.
TEST(SlcReaderRealData, NeghipDecodesAsAnIndependentDecoderDoes) {
    const auto path = test::sharedFile("protein/neghip.slc");
    if (path.empty())
        GTEST_SKIP() << "shared data (protein/neghip.slc) not available";
    const auto v = readVolume(path.string(), "");
    ASSERT_EQ(v->dimensions, glm::ivec3(66));
    EXPECT_EQ(v->spacing, glm::dvec3(1.0));
    ASSERT_EQ(v->bytes.size(), 287496u);
    EXPECT_EQ(std::accumulate(v->bytes.begin(), v->bytes.end(), std::uint64_t(0)), 4824177u);
    EXPECT_EQ(std::count_if(v->bytes.begin(), v->bytes.end(), [](std::uint8_t b) { return b; }),
              121586);
    EXPECT_EQ(v->valueRange, glm::dvec2(0.0, 255.0));
}

}  // namespace
}  // namespace strata
