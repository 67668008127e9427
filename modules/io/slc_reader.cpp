#include "slc_reader.h"

#include <cctype>
#include <cmath>
#include <cstring>
#include <string_view>

#include "core/error.h"
#include "core/limits.h"
#include "core/strings.h"
#include "mapped_file.h"
#include "volume_reader.h"

namespace strata {
namespace {

// The header's words and the binary data after them, read from one buffer: the header is
// ASCII, but the icon and the slices follow a literal 'X' with no separator.
class SlcParser {
public:
    SlcParser(std::string_view data, const VolumeFileContext& context)
        : data_(data), context_(context) {}

    void skipSpace() {
        while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_])))
            ++pos_;
    }
    // A whole number in [lo, hi], named `what` in the error.
    long long integer(const char* what, long long lo, long long hi) {
        const double v = number(what);
        if (v != std::floor(v) || v < double(lo) || v > double(hi)) {
            throw context_.fail(std::string(what) + " " + formatNumber(v) +
                                " is not a whole number from " + std::to_string(lo) + " to " +
                                std::to_string(hi));
        }
        return static_cast<long long>(v);
    }
    double number(const char* what) {
        skipSpace();
        const std::size_t start = pos_;
        while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_])) &&
               data_[pos_] != 'X')
            ++pos_;
        const std::string_view word = data_.substr(start, pos_ - start);
        double v = 0.0;
        if (word.empty() || !parseNumber(word, v)) {
            throw context_.fail(
                std::string("expected the ") + what + ", got " +
                (word.empty() ? std::string("the end of the header") : quoteToken(word)) +
                " at byte " + std::to_string(start));
        }
        return v;
    }
    void expectX(const std::string& where) {
        skipSpace();
        if (pos_ >= data_.size() || data_[pos_] != 'X')
            throw context_.fail("expected 'X' after " + where + " at byte " + std::to_string(pos_));
        ++pos_;
    }
    // The next `n` bytes; throws when the file ends first.
    std::string_view bytes(std::uint64_t n, const std::string& what) {
        if (n > data_.size() - pos_) {
            throw context_.fail("the file ends in " + what + " (" + std::to_string(n) + " bytes, " +
                                std::to_string(data_.size() - pos_) + " left)");
        }
        const std::string_view out = data_.substr(pos_, static_cast<std::size_t>(n));
        pos_ += static_cast<std::size_t>(n);
        return out;
    }
    std::size_t left() const { return data_.size() - pos_; }

private:
    std::string_view data_;
    std::size_t pos_ = 0;
    const VolumeFileContext& context_;
};

// Decodes one slice of runs into `out` (exactly `plane` values).
void decodeSlice(std::string_view runs, std::uint8_t* out, std::size_t plane, int z,
                 const VolumeFileContext& context) {
    const std::string where = "slice " + std::to_string(z);
    std::size_t in = 0, produced = 0;
    for (;;) {
        if (in >= runs.size())
            throw context.fail(where + ": the runs end without their closing 0");
        const auto count = static_cast<std::uint8_t>(runs[in++]);
        const std::size_t n = count & 0x7f;
        if (n == 0)
            break;
        if (produced + n > plane) {
            throw context.fail(where + ": the runs hold more than the slice's " +
                               std::to_string(plane) + " values");
        }
        if (count & 0x80) {
            if (n > runs.size() - in)
                throw context.fail(where + ": a run of literal bytes ends past the slice's data");
            std::memcpy(out + produced, runs.data() + in, n);
            in += n;
        } else {
            if (in >= runs.size())
                throw context.fail(where + ": a repeated run has no value");
            std::memset(out + produced, static_cast<std::uint8_t>(runs[in++]), n);
        }
        produced += n;
    }
    if (produced != plane) {
        throw context.fail(where + ": the runs hold " + std::to_string(produced) + " of the " +
                           std::to_string(plane) + " values");
    }
}

}  // namespace

std::shared_ptr<Volume> readSlc(const std::string& path, const std::string& who) {
    const VolumeFileContext context{path, who};
    const MappedFile file(path);
    SlcParser parser(file.bytes(), context);
    if (parser.integer("magic number", 0, 1LL << 40) != 11111)
        throw context.fail("not an SLC file (the magic number is not 11111)");
    glm::ivec3 dims;
    for (int a = 0; a < 3; ++a)
        dims[a] = static_cast<int>(parser.integer("grid size", 1, 1 << 20));
    if (parser.integer("bits per voxel", 0, 64) != 8)
        throw context.fail("only 8-bit SLC volumes are read (as VTK's reader does)");
    glm::dvec3 spacing;
    for (int a = 0; a < 3; ++a) {
        spacing[a] = parser.number("spacing");
        if (!(std::isfinite(spacing[a]) && spacing[a] > 0.0))
            throw context.fail("spacing " + formatNumber(spacing[a]) + " is not positive");
    }
    for (const char* what : {"unit type", "data origin", "data modification"})
        parser.integer(what, -(1LL << 31), (1LL << 31) - 1);
    const long long compression = parser.integer("compression", 0, 1);
    const auto iconWidth = static_cast<std::uint64_t>(parser.integer("icon width", 0, 1 << 16));
    const auto iconHeight = static_cast<std::uint64_t>(parser.integer("icon height", 0, 1 << 16));
    parser.expectX("the icon's size");
    parser.bytes(3 * iconWidth * iconHeight, "the icon");

    const std::size_t plane = std::size_t(dims.x) * std::size_t(dims.y);
    SizeClaim claim;
    claim.times(std::uint64_t(dims.x))
        .times(std::uint64_t(dims.y))
        .times(std::uint64_t(dims.z), "voxels");
    // What the rest of the file can hold: a raw voxel per byte, at most 127 run values per two
    // bytes.
    const std::uint64_t most = compression == 0 ? parser.left() : parser.left() / 2 * 127 + 127;
    if (!claim.overflows() && claim.value() > most) {
        throw context.fail("header claims " + claim.describe("voxels") + ", more than the " +
                           std::to_string(parser.left()) + " bytes after the header can hold");
    }
    checkAllocation(claim, context);

    auto volume = std::make_shared<Volume>();
    volume->dimensions = dims;
    volume->spacing = spacing;
    volume->format = VoxelFormat::UInt8;
    volume->fieldName = "SLCImage";
    volume->bytes.resize(claim.value());
    for (int z = 0; z < dims.z; ++z) {
        std::uint8_t* out = volume->bytes.data() + std::size_t(z) * plane;
        if (compression == 0) {
            const std::string_view raw = parser.bytes(plane, "slice " + std::to_string(z));
            std::memcpy(out, raw.data(), plane);
            continue;
        }
        const auto size =
            static_cast<std::uint64_t>(parser.integer("compressed size of a slice", 1, 1LL << 40));
        parser.expectX("slice " + std::to_string(z) + "'s size");
        decodeSlice(parser.bytes(size, "slice " + std::to_string(z)), out, plane, z, context);
    }
    finishVolume(*volume, context);
    return volume;
}

}  // namespace strata
