#include "exr_check.h"

#include <cstdint>
#include <cstdio>
#include <iterator>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "mapped_file.h"

namespace strata {
namespace {

// The version field: the file format version in its low byte, flags above (OpenEXR File Layout,
// "Version Field").
constexpr std::uint32_t kVersionMask = 0xff;
constexpr std::uint32_t kTiledFlag = 0x200;
constexpr std::uint32_t kLongNamesFlag = 0x400;
constexpr std::uint32_t kNonImageFlag = 0x800;
constexpr std::uint32_t kMultipartFlag = 0x1000;
constexpr std::uint32_t kKnownFlags = kTiledFlag | kLongNamesFlag | kNonImageFlag | kMultipartFlag;

// Attribute names, type names and channel names: at most 31 bytes, 255 with the long names flag.
constexpr std::size_t kShortNameLength = 31;
constexpr std::size_t kLongNameLength = 255;

std::string hex(std::uint32_t value, int digits) {
    char buffer[16];
    std::snprintf(buffer, sizeof buffer, "0x%0*x", digits, value);
    return buffer;
}

// Bytes of a name as they can stand in a one-line message: printable ASCII as it is, anything
// else as \xNN.
std::string printable(std::string_view text) {
    std::string out;
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u >= 0x20 && u < 0x7f && c != '\\') {
            out += c;
        } else {
            char buffer[8];
            std::snprintf(buffer, sizeof buffer, "\\x%02x", u);
            out += buffer;
        }
    }
    return out;
}

std::uint32_t littleEndian32(const char* p) {
    std::uint32_t value = 0;
    for (int i = 3; i >= 0; --i) {
        value = (value << 8) | static_cast<unsigned char>(p[i]);
    }
    return value;
}

// Reads the little-endian values of an EXR header from a span of bytes: a whole file, or one
// attribute's value.
class Cursor {
public:
    explicit Cursor(std::string_view bytes, std::size_t pos = 0) : bytes_(bytes), pos_(pos) {}

    std::size_t pos() const { return pos_; }
    std::size_t left() const { return bytes_.size() - pos_; }

    std::optional<std::uint32_t> uint32() {
        if (left() < 4) {
            return std::nullopt;
        }
        const std::uint32_t value = littleEndian32(bytes_.data() + pos_);
        pos_ += 4;
        return value;
    }
    std::optional<std::int32_t> int32() {
        const auto value = uint32();
        return value ? std::optional<std::int32_t>(static_cast<std::int32_t>(*value))
                     : std::nullopt;
    }
    std::optional<std::uint8_t> byte() {
        if (left() < 1) {
            return std::nullopt;
        }
        return static_cast<std::uint8_t>(bytes_[pos_++]);
    }
    std::optional<std::uint8_t> peek() const {
        if (left() < 1) {
            return std::nullopt;
        }
        return static_cast<std::uint8_t>(bytes_[pos_]);
    }
    std::string_view take(std::size_t n) {
        const std::string_view out = bytes_.substr(pos_, n);
        pos_ += out.size();
        return out;
    }

    // A NUL-terminated text of at most `longest` bytes (without the NUL).
    enum class Text { Read, TooLong, Ends };
    Text text(std::size_t longest, std::string_view& out) {
        const std::string_view rest = bytes_.substr(pos_, longest + 1);
        const std::size_t nul = rest.find('\0');
        if (nul == std::string_view::npos) {
            out = rest.substr(0, longest);
            return rest.size() > longest ? Text::TooLong : Text::Ends;
        }
        out = rest.substr(0, nul);
        pos_ += nul + 1;
        return Text::Read;
    }

private:
    std::string_view bytes_;
    std::size_t pos_;
};

// Compression methods OpenEXR 3.1 knows, with the scan lines of one block ("Regular Scan Line
// Blocks"; DWAA and DWAB come from the library, the layout document lists 0 to 7).
struct Compression {
    const char* name;
    int linesPerBlock;
};
constexpr Compression kCompressions[] = {
    {"none", 1},   {"rle", 1},  {"zips", 1},  {"zip", 16},  {"piz", 32},
    {"pxr24", 16}, {"b44", 32}, {"b44a", 32}, {"dwaa", 32}, {"dwab", 256},
};
constexpr int kCompressionCount = static_cast<int>(std::size(kCompressions));

// The predefined attribute types of fixed size: OpenEXR reads exactly this many bytes whatever
// the size field says, so another size would make it read the rest of the header from the wrong
// place.
const std::map<std::string_view, std::uint32_t>& fixedSizes() {
    static const std::map<std::string_view, std::uint32_t> sizes = {
        {"box2i", 16},      {"box2f", 16},   {"chromaticities", 32},
        {"compression", 1}, {"double", 8},   {"envmap", 1},
        {"float", 4},       {"int", 4},      {"keycode", 28},
        {"lineOrder", 1},   {"m33f", 36},    {"m33d", 72},
        {"m44f", 64},       {"m44d", 128},   {"rational", 8},
        {"tiledesc", 9},    {"timecode", 8}, {"v2i", 8},
        {"v2f", 8},         {"v2d", 16},     {"v3i", 12},
        {"v3f", 12},        {"v3d", 24},     {"deepImageState", 1},
    };
    return sizes;
}

// The attributes Strata relies on, with the type OpenEXR requires of them.
const std::map<std::string_view, std::string_view>& requiredTypes() {
    static const std::map<std::string_view, std::string_view> types = {
        {"channels", "chlist"},     {"compression", "compression"}, {"dataWindow", "box2i"},
        {"displayWindow", "box2i"}, {"lineOrder", "lineOrder"},     {"tiles", "tiledesc"},
    };
    return types;
}

struct Channel {
    std::string name;
    std::int32_t pixelType = 0;  // 0 UINT, 1 HALF, 2 FLOAT
};

struct Box {
    std::int32_t xMin = 0, yMin = 0, xMax = 0, yMax = 0;
    // In 64 bits: max - min + 1 reaches 2^32.
    std::uint64_t width() const {
        return static_cast<std::uint64_t>(std::int64_t{xMax} - std::int64_t{xMin} + 1);
    }
    std::uint64_t height() const {
        return static_cast<std::uint64_t>(std::int64_t{yMax} - std::int64_t{yMin} + 1);
    }
};

struct TileDescription {
    std::uint32_t xSize = 0, ySize = 0;
    int levelMode = 0;     // 0 one level, 1 mipmap levels, 2 ripmap levels
    int roundingMode = 0;  // 0 down, 1 up
};

// What one header says about its part; the last of a repeated attribute counts, as in OpenEXR.
struct Part {
    std::optional<std::vector<Channel>> channels;
    std::optional<int> compression;
    std::optional<Box> dataWindow;
    std::optional<TileDescription> tiles;
    std::optional<std::string> type;  // multipart and deep files
    std::optional<std::int32_t> chunkCount;
};

// floor(log2(x)) or ceil(log2(x)), x >= 1, as OpenEXR counts mipmap and ripmap levels.
int log2Rounded(std::uint64_t x, int roundingMode) {
    int floor = 0;
    bool exact = true;
    while (x > 1) {
        exact = exact && (x & 1) == 0;
        x >>= 1;
        ++floor;
    }
    return roundingMode == 1 && !exact ? floor + 1 : floor;
}

// The size of a level (OpenEXR's levelSize): the full size halved `level` times, rounded as the
// tile description says, at least 1.
std::uint64_t levelSize(std::uint64_t size, int level, int roundingMode) {
    const std::uint64_t divisor = std::uint64_t{1} << level;
    std::uint64_t out = size / divisor;
    if (roundingMode == 1 && out * divisor < size) {
        ++out;
    }
    return out < 1 ? 1 : out;
}

std::uint64_t tilesAcross(std::uint64_t size, std::uint32_t tileSize) {
    return (size + tileSize - 1) / tileSize;
}

// The tiles of every level, nullopt beyond 64 bits.
std::optional<std::uint64_t> tileCount(const Box& window, const TileDescription& tiles) {
    const std::uint64_t w = window.width(), h = window.height();
    int levelsX = 1, levelsY = 1;
    if (tiles.levelMode == 1) {
        levelsX = levelsY = log2Rounded(w > h ? w : h, tiles.roundingMode) + 1;
    } else if (tiles.levelMode == 2) {
        levelsX = log2Rounded(w, tiles.roundingMode) + 1;
        levelsY = log2Rounded(h, tiles.roundingMode) + 1;
    }
    std::optional<std::uint64_t> total = 0;
    auto add = [&](int lx, int ly) {
        const auto level =
            checkedMultiply(tilesAcross(levelSize(w, lx, tiles.roundingMode), tiles.xSize),
                            tilesAcross(levelSize(h, ly, tiles.roundingMode), tiles.ySize));
        total = level && total ? checkedAdd(*total, *level) : std::nullopt;
    };
    if (tiles.levelMode == 2) {
        for (int ly = 0; ly < levelsY; ++ly) {
            for (int lx = 0; lx < levelsX; ++lx) {
                add(lx, ly);
            }
        }
    } else {
        for (int l = 0; l < levelsX; ++l) {
            add(l, l);
        }
    }
    return total;
}

class ExrWalk {
public:
    explicit ExrWalk(std::string_view bytes) : bytes_(bytes) {}

    void run() {
        if (bytes_.size() < 4 || littleEndian32(bytes_.data()) != 20000630) {
            std::string start;
            for (std::size_t i = 0; i < bytes_.size() && i < 4; ++i) {
                char buffer[4];
                std::snprintf(buffer, sizeof buffer, "%s%02x", i ? " " : "",
                              static_cast<unsigned char>(bytes_[i]));
                start += buffer;
            }
            throw Error("not an OpenEXR file (it must start with the magic number 76 2f 31 01, " +
                        (bytes_.empty() ? std::string("it is empty") : "it starts with " + start) +
                        ")");
        }
        Cursor file(bytes_, 4);
        const auto version = file.uint32();
        if (!version) {
            throw Error("the file ends inside the OpenEXR version field");
        }
        flags_ = *version & ~kVersionMask;
        const std::string field = "OpenEXR version field " + hex(*version, 8);
        if ((*version & kVersionMask) != 2) {
            throw Error(field + ": file format version " + std::to_string(*version & kVersionMask) +
                        ", OpenEXR reads version 2");
        }
        if ((flags_ & ~kKnownFlags) != 0) {
            throw Error(field + ": unknown flag bits " + hex(flags_ & ~kKnownFlags, 0));
        }
        if ((flags_ & kTiledFlag) && (flags_ & (kNonImageFlag | kMultipartFlag))) {
            throw Error(field +
                        ": the single-part tiled flag 0x200 with the deep data flag 0x800 or "
                        "the multipart flag 0x1000");
        }
        multipart_ = (flags_ & kMultipartFlag) != 0;
        longestName_ = (flags_ & kLongNamesFlag) ? kLongNameLength : kShortNameLength;

        std::vector<Part> parts;
        while (true) {
            parts.push_back(readHeader(file, parts.size()));
            checkPart(parts.back(), parts.size() - 1);
            if (!multipart_) {
                break;
            }
            // A multipart file's headers end with an empty header: a lone NUL.
            const auto next = file.peek();
            if (!next) {
                throw Error("the file ends after the " + label(parts.size() - 1) +
                            " (a multipart file's headers end with an empty header)");
            }
            if (*next == 0) {
                file.byte();
                break;
            }
        }
        checkOffsetTables(parts, file.left());
    }

private:
    std::string label(std::size_t part) const {
        return multipart_ ? "part " + std::to_string(part) + " header" : "header";
    }

    std::string nameLimit() const {
        return std::to_string(longestName_) + " bytes" +
               (longestName_ == kShortNameLength
                    ? " (the long names flag 0x400 of the version field is not set)"
                    : "");
    }

    Part readHeader(Cursor& file, std::size_t index) {
        const std::string where = label(index);
        Part part;
        std::string previous;  // the last attribute's name, to say where the file ends
        auto after = [&] {
            return previous.empty() ? std::string("before its first attribute")
                                    : "after attribute '" + previous + "'";
        };
        while (true) {
            std::string_view name;
            switch (file.text(longestName_, name)) {
                case Cursor::Text::Ends:
                    throw Error(where + ": the file ends " + after() +
                                " (a header ends with an empty attribute name)");
                case Cursor::Text::TooLong:
                    throw Error(where + ": attribute name '" + printable(name) +
                                "...' is longer than " + nameLimit());
                case Cursor::Text::Read:
                    break;
            }
            if (name.empty()) {
                return part;
            }
            const std::string shown = printable(name);
            std::string_view type;
            switch (file.text(longestName_, type)) {
                case Cursor::Text::Ends:
                    throw Error(where + ": the file ends inside the type name of attribute '" +
                                shown + "'");
                case Cursor::Text::TooLong:
                    throw Error(where + ": attribute '" + shown + "' has a type name ('" +
                                printable(type) + "...') longer than " + nameLimit());
                case Cursor::Text::Read:
                    break;
            }
            if (type.empty()) {
                throw Error(where + ": attribute '" + shown + "' has an empty type name");
            }
            const std::string what =
                where + ": attribute '" + shown + "' (type '" + printable(type) + "')";
            const auto size = file.int32();
            if (!size) {
                throw Error(where + ": the file ends inside the size of attribute '" + shown + "'");
            }
            if (*size < 0) {
                throw Error(what + " has a negative size, " + std::to_string(*size));
            }
            if (static_cast<std::size_t>(*size) > file.left()) {
                throw Error(what + " claims " + std::to_string(*size) +
                            " bytes, the file holds only " + std::to_string(file.left()) +
                            " bytes after its size");
            }
            readValue(part, what, name, type, file.take(static_cast<std::size_t>(*size)));
            previous = shown;
        }
    }

    void readValue(Part& part, const std::string& what, std::string_view name,
                   std::string_view type, std::string_view value) {
        const auto size = static_cast<std::uint32_t>(value.size());
        if (const auto fixed = fixedSizes().find(type);
            fixed != fixedSizes().end() && fixed->second != size) {
            throw Error(what + " has size " + std::to_string(size) + ", a " + std::string(type) +
                        " takes " + std::to_string(fixed->second) + " bytes");
        }
        if (const auto required = requiredTypes().find(name);
            required != requiredTypes().end() && required->second != type) {
            throw Error(what + ": OpenEXR requires the type '" + std::string(required->second) +
                        "'");
        }
        Cursor in(value);
        if (type == "stringvector") {
            // Strings, each an int length and its bytes; OpenEXR allocates each length.
            for (int i = 1; in.left() > 0; ++i) {
                const auto length = in.int32();
                if (!length || *length < 0 || static_cast<std::size_t>(*length) > in.left()) {
                    throw Error(what + ": string " + std::to_string(i) +
                                (length ? " has the length " + std::to_string(*length)
                                        : std::string(" is cut inside its length")) +
                                ", the attribute holds " + std::to_string(size) + " bytes");
                }
                in.take(static_cast<std::size_t>(*length));
            }
        } else if (type == "preview") {
            // Width and height, then 4 bytes per pixel; OpenEXR allocates the pixels first.
            const auto width = in.uint32(), height = in.uint32();
            if (!width || !height) {
                throw Error(what + " has size " + std::to_string(size) +
                            ", too small for its width and height (8 bytes)");
            }
            SizeClaim pixels;
            pixels.times(*width).times(*height, "pixels").times(4, "bytes");
            if (pixels.overflows() || pixels.value() != in.left()) {
                throw Error(what + " has size " + std::to_string(size) +
                            ": its width and height claim " + pixels.describe() +
                            " after them, there are " + std::to_string(in.left()));
            }
        } else if (type == "chlist") {
            // Any channel list: OpenEXR reads each the same way.
            auto channels = readChannels(what, value);
            if (name == "channels") {
                part.channels = std::move(channels);
            }
        } else if (name == "compression") {
            const int compression = static_cast<unsigned char>(value[0]);
            if (compression >= kCompressionCount) {
                throw Error(what + ": unknown compression " + std::to_string(compression) +
                            " (OpenEXR 3.1 knows 0 to " + std::to_string(kCompressionCount - 1) +
                            ")");
            }
            part.compression = compression;
        } else if (name == "lineOrder") {
            if (static_cast<unsigned char>(value[0]) > 2) {
                throw Error(what + ": unknown line order " +
                            std::to_string(static_cast<unsigned char>(value[0])) +
                            " (0 increasing y, 1 decreasing y, 2 random y)");
            }
        } else if (name == "dataWindow" || name == "displayWindow") {
            Box box;
            box.xMin = *in.int32();
            box.yMin = *in.int32();
            box.xMax = *in.int32();
            box.yMax = *in.int32();
            const std::string corners =
                " (" + std::to_string(box.xMin) + ", " + std::to_string(box.yMin) + ") - (" +
                std::to_string(box.xMax) + ", " + std::to_string(box.yMax) + ")";
            if (box.xMax < box.xMin) {
                throw Error(what + corners + ": xMax " + std::to_string(box.xMax) +
                            " is less than xMin " + std::to_string(box.xMin));
            }
            if (box.yMax < box.yMin) {
                throw Error(what + corners + ": yMax " + std::to_string(box.yMax) +
                            " is less than yMin " + std::to_string(box.yMin));
            }
            if (name == "dataWindow") {
                part.dataWindow = box;
            }
        } else if (name == "tiles") {
            TileDescription tiles;
            tiles.xSize = *in.uint32();
            tiles.ySize = *in.uint32();
            const std::uint8_t mode = *in.byte();
            tiles.levelMode = mode & 0x0f;
            tiles.roundingMode = mode >> 4;
            if (tiles.xSize < 1 || tiles.ySize < 1) {
                throw Error(what + ": tile size " + std::to_string(tiles.xSize) + " x " +
                            std::to_string(tiles.ySize) + " (at least 1 x 1)");
            }
            if (tiles.levelMode > 2 || tiles.roundingMode > 1) {
                throw Error(what + ": unknown mode " + hex(mode, 2) +
                            " (level mode 0 to 2 plus 16 x rounding mode 0 or 1)");
            }
            part.tiles = tiles;
        } else if (name == "type" && type == "string") {
            part.type = std::string(value);
        } else if (name == "chunkCount" && type == "int") {
            part.chunkCount = *in.int32();
        }
    }

    // chlist: channels, each a name, an int pixel type, pLinear, three reserved bytes and two
    // int sampling factors, then an empty name. OpenEXR reads up to the empty name whatever the
    // size says: it must end exactly at the attribute's end.
    std::vector<Channel> readChannels(const std::string& what, std::string_view value) const {
        Cursor in(value);
        std::vector<Channel> channels;
        while (true) {
            const std::string number = "channel " + std::to_string(channels.size() + 1);
            std::string_view name;
            switch (in.text(longestName_, name)) {
                case Cursor::Text::Ends:
                    throw Error(what + " ends inside the name of " + number +
                                " (the list ends with an empty name)");
                case Cursor::Text::TooLong:
                    throw Error(what + ": the name of " + number + " ('" + printable(name) +
                                "...') is longer than " + nameLimit());
                case Cursor::Text::Read:
                    break;
            }
            if (name.empty()) {
                break;
            }
            Channel channel;
            channel.name = printable(name);
            const std::string which = what + ": channel '" + channel.name + "'";
            if (in.left() < 16) {
                throw Error(which + " is cut after its name (16 bytes of type and sampling)");
            }
            channel.pixelType = *in.int32();
            in.take(4);  // pLinear and three reserved bytes
            const std::int32_t xSampling = *in.int32();
            const std::int32_t ySampling = *in.int32();
            if (channel.pixelType < 0 || channel.pixelType > 2) {
                throw Error(which + " has the pixel type " + std::to_string(channel.pixelType) +
                            " (0 UINT, 1 HALF, 2 FLOAT)");
            }
            if (xSampling < 1 || ySampling < 1) {
                throw Error(which + " has the sampling " + std::to_string(xSampling) + " x " +
                            std::to_string(ySampling) + " (at least 1 x 1)");
            }
            channels.push_back(channel);
        }
        if (in.left() > 0) {
            throw Error(what + " ends " + std::to_string(in.left()) +
                        " bytes before the attribute's end");
        }
        return channels;
    }

    bool deep(const Part& part) const {
        return part.type && (*part.type == "deepscanline" || *part.type == "deeptile");
    }

    // Single-part images say so in the version field, every other part in its type.
    std::optional<bool> tiled(const Part& part) const {
        if (!multipart_ && !(flags_ & kNonImageFlag)) {
            return (flags_ & kTiledFlag) != 0;
        }
        if (!part.type) {
            return std::nullopt;
        }
        return *part.type == "tiledimage" || *part.type == "deeptile";
    }

    void checkPart(const Part& part, std::size_t index) const {
        const std::string where = label(index);
        // Every header must have these three (and displayWindow, lineOrder and three more that
        // nothing here needs); the checks below need them, OpenEXR would use defaults.
        if (!part.channels) {
            throw Error(where + " has no 'channels' attribute");
        }
        if (!part.compression) {
            throw Error(where + " has no 'compression' attribute");
        }
        if (!part.dataWindow) {
            throw Error(where + " has no 'dataWindow' attribute");
        }
        if (part.channels->empty()) {
            throw Error(where + ": the channel list 'channels' is empty");
        }
        const auto isTiled = tiled(part);
        if (isTiled.value_or(false) && !part.tiles) {
            throw Error(where + " of a tiled part has no 'tiles' attribute");
        }
        // What reading the part allocates: its pixels (one sample each for deep data) and, for
        // tiles, one tile's.
        std::uint64_t bytesPerPixel = 0;
        bool sameSize = true;
        for (const Channel& c : *part.channels) {
            const std::uint64_t bytes = c.pixelType == 1 ? 2 : 4;
            sameSize = sameSize && bytes == (part.channels->front().pixelType == 1 ? 2u : 4u);
            bytesPerPixel += bytes;
        }
        auto perPixel = [&](SizeClaim& claim) {
            if (sameSize) {
                claim.times(part.channels->size(), "channels")
                    .times(bytesPerPixel / part.channels->size(), "bytes");
            } else {
                claim.times(bytesPerPixel, "bytes per pixel");
            }
        };
        const std::string prefix = multipart_ ? "part " + std::to_string(index) + ": " : "";
        SizeClaim pixels;
        pixels.times(part.dataWindow->width()).times(part.dataWindow->height(), "pixels");
        perPixel(pixels);
        if (const auto problem = allocationProblem(pixels)) {
            throw Error(prefix + *problem);
        }
        if (isTiled.value_or(false)) {
            SizeClaim tile;
            tile.times(part.tiles->xSize).times(part.tiles->ySize, "pixels per tile");
            perPixel(tile);
            if (const auto problem = allocationProblem(tile)) {
                throw Error(prefix + *problem);
            }
        }
    }

    // Component four: one offset table per part, 8 bytes per chunk, right after the headers.
    void checkOffsetTables(const std::vector<Part>& parts, std::size_t available) const {
        std::uint64_t before = 0;  // bytes of the tables of earlier parts
        for (std::size_t p = 0; p < parts.size(); ++p) {
            const Part& part = parts[p];
            std::optional<std::uint64_t> chunks;
            std::string what;
            const auto isTiled = tiled(part);
            if (part.chunkCount) {
                if (*part.chunkCount < 0) {
                    throw Error(label(p) + ": attribute 'chunkCount' is negative, " +
                                std::to_string(*part.chunkCount));
                }
                chunks = static_cast<std::uint64_t>(*part.chunkCount);
                what = "chunk offset table: chunkCount " + std::to_string(*chunks);
            }
            // The chunks the data window makes, for the image parts (the deep ones take their
            // count from chunkCount).
            if (isTiled.has_value() && !(deep(part) && part.chunkCount)) {
                std::optional<std::uint64_t> computed;
                std::string how;
                if (*isTiled) {
                    const char* levels[] = {"one level", "mipmap levels", "ripmap levels"};
                    computed = tileCount(*part.dataWindow, *part.tiles);
                    how = "tile offset table: " +
                          (computed ? formatCount(*computed) : std::string("more than 2^64")) +
                          " tiles of " + std::to_string(part.tiles->xSize) + " x " +
                          std::to_string(part.tiles->ySize) + " pixels (" +
                          levels[part.tiles->levelMode] + ")";
                } else {
                    const Compression& c = kCompressions[*part.compression];
                    const std::uint64_t lines = part.dataWindow->height();
                    computed = (lines + c.linesPerBlock - 1) / c.linesPerBlock;
                    how = "line offset table: " + std::to_string(lines) + " lines at " +
                          std::to_string(c.linesPerBlock) + " per block (compression " + c.name +
                          ") make " + formatCount(*computed) + " blocks";
                }
                if (!chunks || !computed || *computed > *chunks) {
                    chunks = computed;
                    what = how;
                }
            }
            if (what.empty()) {
                continue;  // a multipart or deep part without type nor chunkCount
            }
            const auto bytes = chunks ? checkedMultiply(*chunks, 8) : std::nullopt;
            const auto end = bytes ? checkedAdd(before, *bytes) : std::nullopt;
            if (!end || *end > available) {
                throw Error((multipart_ ? "part " + std::to_string(p) + ": " : std::string()) +
                            what + " x 8 bytes = " +
                            (bytes ? formatCount(*bytes) : std::string("more than 2^64")) +
                            " bytes, the file holds only " + std::to_string(available) +
                            " bytes after the " + (multipart_ ? "headers" : "header") +
                            (before > 0 ? " (" + std::to_string(before) +
                                              " of them for the tables of earlier parts)"
                                        : std::string()));
            }
            before = *end;
        }
    }

    std::string_view bytes_;
    std::uint32_t flags_ = 0;
    bool multipart_ = false;
    std::size_t longestName_ = kShortNameLength;
};

}  // namespace

void checkExrFile(const std::string& path) {
    const MappedFile file(path);
    ExrWalk(file.bytes()).run();
}

}  // namespace strata
