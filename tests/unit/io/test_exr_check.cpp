// The OpenEXR pre-check (io/exr_check.h): valid files pass, and the shapes the fuzzer found
// (fuzz/regressions/exr/), rebuilt byte by byte, fail through readImage with one clear line
// before OpenImageIO and OpenEXR see them.

#include "io/exr_check.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "io/image_io.h"
#include "io_test_support.h"

namespace strata {
namespace {

using test::errorMessage;
using test::ScopedEnv;
using test::TempDir;
using test::writeText;

std::string int32(std::int64_t value) {
    const auto v = static_cast<std::uint32_t>(value);
    std::string out(4, '\0');
    for (int i = 0; i < 4; ++i) {
        out[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    }
    return out;
}

std::string uint64(std::uint64_t v) {
    std::string out(8, '\0');
    for (int i = 0; i < 8; ++i) {
        out[i] = static_cast<char>((v >> (8 * i)) & 0xff);
    }
    return out;
}

std::string box2i(int xMin, int yMin, int xMax, int yMax) {
    return int32(xMin) + int32(yMin) + int32(xMax) + int32(yMax);
}

// chlist: name, pixel type, pLinear and 3 reserved bytes, x and y sampling; an empty name ends it.
std::string channel(const std::string& name, int pixelType, int xSampling = 1, int ySampling = 1) {
    return name + '\0' + int32(pixelType) + std::string(4, '\0') + int32(xSampling) +
           int32(ySampling);
}

std::string attribute(const std::string& name, const std::string& type, const std::string& value,
                      std::int64_t size = -2) {
    return name + '\0' + type + '\0' + int32(size == -2 ? value.size() : size) + value;
}

// A header as a list of attributes, each replaceable by name.
struct Header {
    std::vector<std::pair<std::string, std::string>> attributes;  // name, its bytes

    Header& set(const std::string& name, const std::string& type, const std::string& value) {
        for (auto& [n, bytes] : attributes) {
            if (n == name) {
                bytes = attribute(name, type, value);
                return *this;
            }
        }
        attributes.emplace_back(name, attribute(name, type, value));
        return *this;
    }
    Header& remove(const std::string& name) {
        std::erase_if(attributes, [&](const auto& a) { return a.first == name; });
        return *this;
    }
    Header& insertFirst(const std::string& name, const std::string& bytes) {
        attributes.insert(attributes.begin(), {name, bytes});
        return *this;
    }
    std::string bytes() const {
        std::string out;
        for (const auto& a : attributes) {
            out += a.second;
        }
        return out + '\0';
    }
};

// The attributes every OpenEXR header has, for a 2 x 2 image of half B, G, R.
Header standardHeader() {
    Header h;
    h.set("channels", "chlist", channel("B", 1) + channel("G", 1) + channel("R", 1) + '\0')
        .set("compression", "compression", std::string(1, '\0'))
        .set("dataWindow", "box2i", box2i(0, 0, 1, 1))
        .set("displayWindow", "box2i", box2i(0, 0, 1, 1))
        .set("lineOrder", "lineOrder", std::string(1, '\0'))
        .set("pixelAspectRatio", "float", int32(0x3f800000))
        .set("screenWindowCenter", "v2f", std::string(8, '\0'))
        .set("screenWindowWidth", "float", int32(0x3f800000));
    return h;
}

const std::string kMagic("\x76\x2f\x31\x01", 4);

// A complete uncompressed scan line file: magic, version, the header, the line offset table and
// one block per line (y, size, then B, G and R of both pixels as half: 0.25, 0.5, 1).
std::string scanLineFile(const Header& header, std::uint32_t version = 2) {
    const std::string head = kMagic + int32(version) + header.bytes();
    std::string line;
    for (const char* half : {"\x00\x34", "\x00\x38", "\x00\x3c"}) {
        line += std::string(half, 2) + std::string(half, 2);
    }
    std::string table, blocks;
    const std::size_t firstBlock = head.size() + 2 * 8;
    for (int y = 0; y < 2; ++y) {
        table += uint64(firstBlock + blocks.size());
        blocks += int32(y) + int32(static_cast<std::int64_t>(line.size())) + line;
    }
    return head + table + blocks;
}

class ExrCheck : public ::testing::Test {
protected:
    // The message readImage gives for `bytes` written to `name` in the test's folder.
    std::string readError(const std::string& bytes, const std::string& name = "bad.exr") {
        writeText(dir_.file(name), bytes);
        return errorMessage([&] { readImage(dir_.file(name)); });
    }
    // What readImage puts before the check's message.
    std::string prefix(const std::string& name = "bad.exr") const {
        return "ImageReader: cannot read '" + dir_.file(name) + "': ";
    }
    // Writes `bytes` to `name` and runs the check alone (files readImage would go on to read
    // with OpenImageIO, where the hand-built pixel data is not the point).
    void check(const std::string& bytes, const std::string& name = "good.exr") const {
        writeText(dir_.file(name), bytes);
        checkExrFile(dir_.file(name));
    }

    TempDir dir_;
};

TEST_F(ExrCheck, FileWrittenByStrataPassesAndReadsBack) {
    Image image(7, 3);
    for (std::size_t i = 0; i < image.color.size(); ++i) {
        image.color[i] = glm::vec4(0.1f * static_cast<float>(i), 0.5f, 0.25f, 0.75f);
        image.depth[i] = i % 2 ? std::numeric_limits<float>::infinity() : 2.5f;
    }
    const std::string path = dir_.file("strata.exr");
    writeImage(image, path, ImageFormat::Exr);
    EXPECT_NO_THROW(checkExrFile(path));
    const Image back = readImage(path);
    ASSERT_EQ(back.width, 7);
    ASSERT_EQ(back.height, 3);
    EXPECT_EQ(back.color, image.color);
    EXPECT_EQ(back.depth, image.depth);
}

TEST_F(ExrCheck, HandBuiltFileReads) {
    const std::string path = dir_.file("built.exr");
    writeText(path, scanLineFile(standardHeader()));
    const Image image = readImage(path);
    ASSERT_EQ(image.width, 2);
    ASSERT_EQ(image.height, 2);
    EXPECT_EQ(image.color[3], glm::vec4(1.0f, 0.5f, 0.25f, 1.0f));
}

// oom-4484ec5c...: a string attribute whose size claims 1.6 GB in a 196-byte file; OpenEXR
// allocated and zero-filled it (Imf::TypedAttribute<std::string>::readValueFrom).
TEST_F(ExrCheck, HugeStringAttribute) {
    Header header = standardHeader();
    header.insertFirst("comment", attribute("comment", "string", "oiiotool", 1600000000));
    const std::string bytes = scanLineFile(header);
    const std::size_t after = bytes.size() - (8 + std::strlen("comment") + 1 + 7 + 4);
    EXPECT_EQ(readError(bytes), prefix() +
                                    "header: attribute 'comment' (type 'string') claims "
                                    "1600000000 bytes, the file holds only " +
                                    std::to_string(after) + " bytes after its size");
}

TEST_F(ExrCheck, NegativeAttributeSize) {
    Header header = standardHeader();
    header.insertFirst("comment", attribute("comment", "string", "", -1));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() + "header: attribute 'comment' (type 'string') has a negative size, -1");
}

TEST_F(ExrCheck, AttributeRunningPastTheEnd) {
    // The last attribute claims 100 bytes; 10 follow it.
    const std::string bytes =
        kMagic + int32(2) +
        standardHeader().bytes().substr(0, standardHeader().bytes().size() - 1) +
        attribute("comment", "string", std::string(10, 'x'), 100);
    EXPECT_EQ(readError(bytes), prefix() +
                                    "header: attribute 'comment' (type 'string') claims 100 "
                                    "bytes, the file holds only 10 bytes after its size");
}

TEST_F(ExrCheck, WindowWithMaxBelowMin) {
    Header header = standardHeader();
    header.set("dataWindow", "box2i", box2i(0, 0, -1, 1));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'dataWindow' (type 'box2i') (0, 0) - (-1, 1): xMax -1 is "
                  "less than xMin 0");
    header.set("dataWindow", "box2i", box2i(0, 0, 1, 1))
        .set("displayWindow", "box2i", box2i(0, 5, 1, -2147483647 - 1));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'displayWindow' (type 'box2i') (0, 5) - (1, -2147483648): "
                  "yMax -2147483648 is less than yMin 5");
    header.set("displayWindow", "box2i", box2i(0, 0, 1, 1) + "xx");
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'displayWindow' (type 'box2i') has size 18, a box2i takes "
                  "16 bytes");
}

TEST_F(ExrCheck, HugeDataWindow) {
    // Width and height from the full int range: computed in 64 bits.
    Header header = standardHeader();
    header.set("dataWindow", "box2i", box2i(-2147483647 - 1, -2147483647 - 1, 2147483647, 9));
    {
        const ScopedEnv limit("STRATA_MAX_ALLOCATION", "1G");
        EXPECT_EQ(readError(scanLineFile(header)),
                  prefix() +
                      "header claims 4294967296 x 2147483658 pixels x 3 channels x 2 bytes, "
                      "which overflows 64 bits");
        header.set("dataWindow", "box2i", box2i(0, 0, 99999, 99999));
        EXPECT_EQ(readError(scanLineFile(header)),
                  prefix() +
                      "header claims 100000 x 100000 pixels x 3 channels x 2 bytes = 6e10 bytes, "
                      "more than the allocation limit of 1.0 GiB; set STRATA_MAX_ALLOCATION to "
                      "raise it");
    }
    // Within the limit, the line offset table must still be in the file.
    const ScopedEnv limit("STRATA_MAX_ALLOCATION", "1T");
    header.set("dataWindow", "box2i", box2i(0, 0, 9, 99999999));
    const std::string bytes = scanLineFile(header);
    const std::size_t after = bytes.size() - (8 + header.bytes().size());
    EXPECT_EQ(readError(bytes), prefix() +
                                    "line offset table: 100000000 lines at 1 per block "
                                    "(compression none) make 1e8 blocks x 8 bytes = 8e8 bytes, "
                                    "the file holds only " +
                                    std::to_string(after) + " bytes after the header");
    header.set("compression", "compression", std::string(1, '\x03'));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "line offset table: 100000000 lines at 16 per block (compression zip) make "
                  "6.25e6 blocks x 8 bytes = 5e7 bytes, the file holds only " +
                  std::to_string(after) + " bytes after the header");
}

TEST_F(ExrCheck, CutFile) {
    const Header header = standardHeader();
    const std::string bytes = scanLineFile(header);
    const std::size_t headerEnd = 8 + header.bytes().size();
    // Inside the header, three bytes into the name after 'compression'.
    const std::size_t compressionEnd =
        8 + header.attributes[0].second.size() + header.attributes[1].second.size();
    EXPECT_EQ(readError(bytes.substr(0, compressionEnd + 3)),
              prefix() +
                  "header: the file ends after attribute 'compression' (a header ends with an "
                  "empty attribute name)");
    EXPECT_EQ(readError(bytes.substr(0, compressionEnd - 1)),
              prefix() +
                  "header: attribute 'compression' (type 'compression') claims 1 bytes, the file "
                  "holds only 0 bytes after its size");
    EXPECT_EQ(readError(bytes.substr(0, compressionEnd - 2)),
              prefix() + "header: the file ends inside the size of attribute 'compression'");
    EXPECT_EQ(readError(bytes.substr(0, 8)),
              prefix() +
                  "header: the file ends before its first attribute (a header ends with an empty "
                  "attribute name)");
    // Inside the line offset table.
    EXPECT_EQ(readError(bytes.substr(0, headerEnd + 12)),
              prefix() +
                  "line offset table: 2 lines at 1 per block (compression none) make 2 blocks x "
                  "8 bytes = 16 bytes, the file holds only 12 bytes after the header");
    EXPECT_EQ(readError(bytes.substr(0, 6)),
              prefix() + "the file ends inside the OpenEXR version field");
    EXPECT_EQ(readError(""), prefix() +
                                 "not an OpenEXR file (it must start with the magic number 76 2f "
                                 "31 01, it is empty)");
}

TEST_F(ExrCheck, BadMagicAndVersion) {
    const std::string bytes = scanLineFile(standardHeader());
    EXPECT_EQ(readError("\x76\x2f\x31\x02" + bytes.substr(4)),
              prefix() +
                  "not an OpenEXR file (it must start with the magic number 76 2f 31 01, it "
                  "starts with 76 2f 31 02)");
    EXPECT_EQ(readError(scanLineFile(standardHeader(), 1)),
              prefix() +
                  "OpenEXR version field 0x00000001: file format version 1, OpenEXR reads "
                  "version 2");
    EXPECT_EQ(readError(scanLineFile(standardHeader(), 0x2102)),
              prefix() + "OpenEXR version field 0x00002102: unknown flag bits 0x2100");
    EXPECT_EQ(readError(scanLineFile(standardHeader(), 0x1202)),
              prefix() +
                  "OpenEXR version field 0x00001202: the single-part tiled flag 0x200 with the "
                  "deep data flag 0x800 or the multipart flag 0x1000");
}

// The fuzzer's timeout input: an attribute name of 137 bytes without the long names flag, then
// a string claiming 825 MB. OpenEXR 3.1 reads names of up to 255 bytes whatever the flag, then
// allocates and zero-fills the string before the read runs out of file (seconds under the
// sanitizers). Either rule refuses it.
TEST_F(ExrCheck, LongNameAndHugeStringOfTheTimeoutInput) {
    const std::string name = std::string(23, '\xff') + std::string(114, 'p');
    std::string shown;  // the name as messages show it
    for (int i = 0; i < 23; ++i) {
        shown += "\\xff";
    }
    Header header = standardHeader();
    header.insertFirst(name, attribute(name, "string", "OpenIma", 824979855));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() + "header: attribute name '" + shown + "pppppppp" +
                  "...' is longer than 31 bytes (the long names flag 0x400 of the version "
                  "field is not set)");
    const std::string bytes = scanLineFile(header, 0x402);
    const std::size_t after = bytes.size() - (8 + name.size() + 1 + 7 + 4);
    EXPECT_EQ(readError(bytes), prefix() + "header: attribute '" + shown + std::string(114, 'p') +
                                    "' (type 'string') claims 824979855 bytes, the file holds "
                                    "only " +
                                    std::to_string(after) + " bytes after its size");
    // 255 bytes is the longest any name may be.
    const std::string longest(256, 'n');
    Header tooLong = standardHeader();
    tooLong.insertFirst(longest, attribute(longest, "string", "x"));
    EXPECT_EQ(readError(scanLineFile(tooLong, 0x402)), prefix() + "header: attribute name '" +
                                                           std::string(255, 'n') +
                                                           "...' is longer than 255 bytes");
}

TEST_F(ExrCheck, EmptyTypeNameOfTheOomInputs) {
    Header header = standardHeader();
    header.insertFirst("v/1", attribute("v/1", "", "", 1769489664));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() + "header: attribute 'v/1' has an empty type name");
}

TEST_F(ExrCheck, ChannelLists) {
    Header header = standardHeader();
    header.set("channels", "chlist", std::string(1, '\0'));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() + "header: the channel list 'channels' is empty");
    // oom-6c511e00...: a channel's x sampling of -100663552.
    header.set("channels", "chlist", channel("A", 2, -100663552) + channel("B", 2) + '\0');
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'chlist'): channel 'A' has the sampling "
                  "-100663552 x 1 (at least 1 x 1)");
    header.set("channels", "chlist", channel("A", 7) + '\0');
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'chlist'): channel 'A' has the pixel type "
                  "7 (0 UINT, 1 HALF, 2 FLOAT)");
    header.set("channels", "chlist", channel("A", 1));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'chlist') ends inside the name of channel "
                  "2 (the list ends with an empty name)");
    header.set("channels", "chlist", channel("A", 1) + '\0' + "zz");
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'chlist') ends 2 bytes before the "
                  "attribute's end");
    header.set("channels", "chlist", channel("A", 1).substr(0, 10));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'chlist'): channel 'A' is cut after its "
                  "name (16 bytes of type and sampling)");
    header.set("channels", "string", "RGB");
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'channels' (type 'string'): OpenEXR requires the type "
                  "'chlist'");
    header.remove("channels");
    EXPECT_EQ(readError(scanLineFile(header)), prefix() + "header has no 'channels' attribute");
}

TEST_F(ExrCheck, CompressionLineOrderPreviewAndStringVectors) {
    Header header = standardHeader();
    header.set("compression", "compression", std::string(1, '\x0a'));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'compression' (type 'compression'): unknown compression 10 "
                  "(OpenEXR 3.1 knows 0 to 9)");
    header = standardHeader();
    header.set("lineOrder", "lineOrder", std::string(1, '\x03'));
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'lineOrder' (type 'lineOrder'): unknown line order 3 (0 "
                  "increasing y, 1 decreasing y, 2 random y)");
    header = standardHeader();
    header.set("preview", "preview", int32(65535) + int32(65535) + "rgba");
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'preview' (type 'preview') has size 12: its width and "
                  "height claim 65535 x 65535 pixels x 4 bytes = 1.72e10 bytes after them, there "
                  "are 4");
    header = standardHeader();
    header.set("views", "stringvector", int32(4) + "left" + int32(2000000000) + "right");
    EXPECT_EQ(readError(scanLineFile(header)),
              prefix() +
                  "header: attribute 'views' (type 'stringvector'): string 2 has the length "
                  "2000000000, the attribute holds 17 bytes");
    // Valid ones pass, and so does a header without the attributes the check does not need.
    header = standardHeader();
    header.remove("displayWindow").remove("lineOrder").remove("pixelAspectRatio");
    EXPECT_NO_THROW(check(scanLineFile(header)));
    header = standardHeader();
    header.set("preview", "preview", int32(1) + int32(2) + std::string(8, 'p'))
        .set("views", "stringvector", int32(4) + "left" + int32(5) + "right")
        .set("compression", "compression", std::string(1, '\x09'));
    EXPECT_NO_THROW(check(scanLineFile(header)));
}

TEST_F(ExrCheck, Tiles) {
    // A single-part tiled file: its offset table counts the tiles of every level.
    Header header = standardHeader();
    header.set("dataWindow", "box2i", box2i(0, 0, 99, 49))
        .set("tiles", "tiledesc", int32(16) + int32(16) + std::string(1, '\x01'));
    const std::string head = kMagic + int32(0x202) + header.bytes();
    // Mipmap levels (round down): 100 x 50, 50 x 25, 25 x 12, 12 x 6, 6 x 3, 3 x 1, 1 x 1:
    // 7 x 4 + 4 x 2 + 2 x 1 + 1 + 1 + 1 + 1 = 42 tiles.
    EXPECT_EQ(readError(head + std::string(42 * 8 - 1, '\0')),
              prefix() +
                  "tile offset table: 42 tiles of 16 x 16 pixels (mipmap levels) x 8 bytes = 336 "
                  "bytes, the file holds only 335 bytes after the header");
    EXPECT_NO_THROW(check(head + std::string(42 * 8, '\0')));
    // Ripmap levels, rounded up: widths 100, 50, 25, 13, 7, 4, 2, 1 (7 + 4 + 2 + 5 x 1 = 18
    // tiles across), heights 50, 25, 13, 7, 4, 2, 1 (4 + 2 + 5 x 1 = 11 tiles down).
    header.set("tiles", "tiledesc", int32(16) + int32(16) + std::string(1, '\x12'));
    EXPECT_EQ(readError(kMagic + int32(0x202) + header.bytes()),
              prefix() +
                  "tile offset table: 198 tiles of 16 x 16 pixels (ripmap levels) x 8 bytes = "
                  "1584 bytes, the file holds only 0 bytes after the header");
    header.set("tiles", "tiledesc", int32(0) + int32(16) + std::string(1, '\0'));
    EXPECT_EQ(readError(kMagic + int32(0x202) + header.bytes()),
              prefix() +
                  "header: attribute 'tiles' (type 'tiledesc'): tile size 0 x 16 (at least 1 x "
                  "1)");
    header.set("tiles", "tiledesc", int32(16) + int32(16) + std::string(1, '\x03'));
    EXPECT_EQ(readError(kMagic + int32(0x202) + header.bytes()),
              prefix() +
                  "header: attribute 'tiles' (type 'tiledesc'): unknown mode 0x03 (level mode 0 "
                  "to 2 plus 16 x rounding mode 0 or 1)");
    // OpenEXR allocates a whole tile, whatever the image's size.
    header.set("tiles", "tiledesc", int32(100000) + int32(100000) + std::string(1, '\0'));
    {
        const ScopedEnv limit("STRATA_MAX_ALLOCATION", "1G");
        EXPECT_EQ(readError(kMagic + int32(0x202) + header.bytes()),
                  prefix() +
                      "header claims 100000 x 100000 pixels per tile x 3 channels x 2 bytes "
                      "= 6e10 bytes, more than the allocation limit of 1.0 GiB; set "
                      "STRATA_MAX_ALLOCATION to raise it");
    }
    header.remove("tiles");
    EXPECT_EQ(readError(kMagic + int32(0x202) + header.bytes()),
              prefix() + "header of a tiled part has no 'tiles' attribute");
}

// Multipart and deep files (a later issue writes them) pass the header walk; the offset tables
// take their size from chunkCount.
TEST_F(ExrCheck, MultipartAndDeepHeaders) {
    Header first = standardHeader();
    first.set("name", "string", "left").set("type", "string", "scanlineimage");
    first.set("chunkCount", "int", int32(2));
    Header second = first;
    second.set("name", "string", "right")
        .set("type", "string", "tiledimage")
        .set("tiles", "tiledesc", int32(16) + int32(16) + std::string(1, '\0'))
        .set("chunkCount", "int", int32(1));
    const std::string headers = kMagic + int32(0x1002) + first.bytes() + second.bytes() + '\0';
    EXPECT_NO_THROW(check(headers + std::string(3 * 8, '\0')));
    EXPECT_EQ(readError(headers + std::string(3 * 8 - 1, '\0')),
              prefix() +
                  "part 1: chunk offset table: chunkCount 1 x 8 bytes = 8 bytes, the file holds "
                  "only 23 bytes after the headers (16 of them for the tables of earlier parts)");
    const std::string unended = kMagic + int32(0x1002) + first.bytes() + second.bytes();
    EXPECT_EQ(readError(unended),
              prefix() +
                  "the file ends after the part 1 header (a multipart file's headers end with an "
                  "empty header)");
    second.set("chunkCount", "int", int32(-4));
    EXPECT_EQ(readError(kMagic + int32(0x1002) + first.bytes() + second.bytes() + '\0' +
                        std::string(64, '\0')),
              prefix() + "part 1 header: attribute 'chunkCount' is negative, -4");
    second.set("chunkCount", "int", int32(1)).remove("compression");
    EXPECT_EQ(readError(kMagic + int32(0x1002) + first.bytes() + second.bytes() + '\0'),
              prefix() + "part 1 header has no 'compression' attribute");

    Header deep = standardHeader();
    deep.set("name", "string", "deep")
        .set("type", "string", "deepscanline")
        .set("version", "int", int32(1))
        .set("maxSamplesPerPixel", "int", int32(-1))
        .set("chunkCount", "int", int32(2));
    EXPECT_NO_THROW(check(kMagic + int32(0x802) + deep.bytes() + std::string(2 * 8, '\0')));
}

// OpenImageIO tries its other readers when the one the name picks refuses a file, so an EXR
// named .png reaches OpenEXR: the magic number is enough for the check.
TEST_F(ExrCheck, ExrUnderAnotherNameIsCheckedToo) {
    Header header = standardHeader();
    header.insertFirst("comment", attribute("comment", "string", "", 1600000000));
    const std::string message = readError(scanLineFile(header), "image.png");
    EXPECT_EQ(
        message.rfind(prefix("image.png") + "header: attribute 'comment' (type 'string') claims "
                                            "1600000000 bytes",
                      0),
        0u)
        << message;
    // And a file named .exr that is something else is not an OpenEXR file.
    EXPECT_EQ(readError("\x89PNG\r\n\x1a\n", "image.EXR"),
              prefix("image.EXR") +
                  "not an OpenEXR file (it must start with the magic number 76 2f 31 01, it "
                  "starts with 89 50 4e 47)");
}

}  // namespace
}  // namespace strata
