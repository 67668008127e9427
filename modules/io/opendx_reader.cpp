#include "opendx_reader.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "core/strings.h"
#include "reader_support.h"
#include "volume_reader.h"

namespace strata {
namespace {

struct DxArray {
    std::string name;
    int components = 1;
    std::size_t line = 0;
    std::vector<float> values;  // file order: last grid index fastest, components innermost
};

std::string unquote(std::string_view word) {
    if (word.size() >= 2 && word.front() == '"' && word.back() == '"') {
        return std::string(word.substr(1, word.size() - 2));
    }
    return std::string(word);
}

bool isNumber(std::string_view word) {
    double v;
    return parseNumber(word, v);
}

class DxParser {
public:
    DxParser(const std::string& text, const VolumeFileContext& context)
        : scanner_(text), textSize_(text.size()), context_(context) {}

    void parse() {
        std::string_view line;
        while (scanner_.nextLine(line)) {
            const std::size_t lineNumber = scanner_.line();
            const auto words = splitWords(line);
            if (words.empty() || words[0].front() == '#')
                continue;
            if (words[0] == "object") {
                object(words, lineNumber);
            } else if (words[0] == "origin") {
                origin_ = vec3(words, lineNumber, "origin");
            } else if (words[0] == "delta") {
                if (deltas_.size() == 3) {
                    throw context_.failAt(lineNumber,
                                          "a fourth 'delta' line (a 3D grid has three)");
                }
                deltas_.push_back(vec3(words, lineNumber, "delta"));
                if (deltas_.size() == 1)
                    deltaLine_ = lineNumber;
            } else if (words[0] == "attribute" || words[0] == "component") {
                continue;
            } else if (words[0] == "end") {
                break;
            } else if (isNumber(words[0]) && !arrays_.empty()) {
                const DxArray& last = arrays_.back();
                throw context_.failAt(lineNumber,
                                      "more values than the " + std::to_string(last.values.size()) +
                                          " announced on line " + std::to_string(last.line));
            } else {
                throw context_.failAt(lineNumber, "unexpected " + quoteToken(words[0]) +
                                                      " (expected object, origin, delta, "
                                                      "attribute, component or end)");
            }
        }
    }

    std::shared_ptr<Volume> volume(const std::string& field) {
        if (!counts_) {
            throw context_.fail(
                "no 'object ... class gridpositions counts nx ny nz' line "
                "(only regular grids are supported)");
        }
        if (!origin_)
            throw context_.fail("no 'origin' line");
        if (deltas_.size() != 3) {
            throw context_.fail("expected three 'delta' lines, found " +
                                std::to_string(deltas_.size()));
        }
        if (arrays_.empty())
            throw context_.fail("no 'object ... class array' with the values");
        std::vector<std::string> names;
        for (const auto& a : arrays_)
            names.push_back(a.name);
        DxArray& array = arrays_[selectField(names, field, context_)];

        const glm::ivec3 n = *counts_;
        auto volume = std::make_shared<Volume>();
        volume->dimensions = n;
        volume->components = array.components;
        volume->fieldName = array.name;
        volume->origin = *origin_;
        setVolumeAxes(*volume, glm::dmat3(deltas_[0], deltas_[1], deltas_[2]), context_,
                      deltaLine_);
        // The file lists the last index fastest; Volume keeps x fastest.
        const std::size_t c = static_cast<std::size_t>(array.components);
        const std::size_t expected = static_cast<std::size_t>(n.x) * n.y * n.z * c;
        if (array.values.size() != expected) {
            throw context_.fail("array '" + array.name + "' holds " +
                                std::to_string(array.values.size()) + " values, but the grid (" +
                                std::to_string(n.x) + " x " + std::to_string(n.y) + " x " +
                                std::to_string(n.z) + " points x " + std::to_string(c) +
                                " components) needs " + std::to_string(expected));
        }
        std::vector<float> voxels(array.values.size());
        std::size_t from = 0;
        for (int i = 0; i < n.x; ++i) {
            for (int j = 0; j < n.y; ++j) {
                for (int k = 0; k < n.z; ++k) {
                    const std::size_t to = ((static_cast<std::size_t>(k) * n.y + j) * n.x + i) * c;
                    for (std::size_t m = 0; m < c; ++m)
                        voxels[to + m] = array.values[from++];
                }
            }
        }
        volume->format = VoxelFormat::Float32;
        volume->bytes.resize(voxels.size() * sizeof(float));
        std::memcpy(volume->bytes.data(), voxels.data(), volume->bytes.size());
        finishVolume(*volume, context_);
        return volume;
    }

private:
    glm::dvec3 vec3(const std::vector<std::string_view>& words, std::size_t line,
                    const char* what) {
        glm::dvec3 v;
        if (words.size() != 4) {
            throw context_.failAt(line, std::string("expected '") + what + " x y z'");
        }
        for (int i = 0; i < 3; ++i) {
            if (!parseNumber(words[static_cast<std::size_t>(i) + 1], v[i])) {
                throw context_.failAt(line, std::string("'") + what + "': expected a number, got " +
                                                quoteToken(words[static_cast<std::size_t>(i) + 1]));
            }
        }
        return v;
    }

    glm::ivec3 counts(const std::vector<std::string_view>& words, std::size_t at,
                      std::size_t line) {
        if (words.size() < at + 1 || words[at] != "counts") {
            throw context_.failAt(line, "expected 'counts nx ny nz'");
        }
        if (words.size() != at + 4) {
            throw context_.failAt(line, "expected three counts (a 3D grid), got " +
                                            std::to_string(words.size() - at - 1));
        }
        glm::ivec3 n;
        for (int i = 0; i < 3; ++i) {
            long long v;
            const std::string_view w = words[at + 1 + static_cast<std::size_t>(i)];
            if (!parseInteger(w, v) || v < 1 || v > (1 << 20)) {
                throw context_.failAt(line, "invalid count " + quoteToken(w));
            }
            n[i] = static_cast<int>(v);
        }
        if (static_cast<long long>(n.x) * n.y * n.z > (1LL << 31)) {
            throw context_.failAt(line, "a grid of more than 2^31 points is not supported");
        }
        return n;
    }

    void object(const std::vector<std::string_view>& words, std::size_t line) {
        if (words.size() < 4 || words[2] != "class") {
            throw context_.failAt(line, "expected 'object <name> class <class> ...'");
        }
        const std::string name = unquote(words[1]);
        const std::string_view kind = words[3];
        if (kind == "gridpositions") {
            counts_ = counts(words, 4, line);
        } else if (kind == "gridconnections") {
            const glm::ivec3 n = counts(words, 4, line);
            if (counts_ && n != *counts_) {
                throw context_.failAt(line,
                                      "gridconnections counts differ from the gridpositions "
                                      "counts");
            }
        } else if (kind == "array") {
            array(name, words, line);
        } else if (kind == "field") {
            return;  // names the parts; the grid and the values are all we need
        } else {
            throw context_.failAt(line, "unsupported object class " + quoteToken(kind) +
                                            " (supported: gridpositions, gridconnections, array, "
                                            "field)");
        }
    }

    void array(const std::string& name, const std::vector<std::string_view>& words,
               std::size_t line) {
        DxArray a;
        a.name = name;
        a.line = line;
        long long items = -1, rank = 0, shape = 1;
        bool follows = false;
        for (std::size_t i = 4; i < words.size(); ++i) {
            const std::string_view w = words[i];
            auto number = [&](long long& out) {
                if (i + 1 >= words.size() || !parseInteger(words[i + 1], out)) {
                    throw context_.failAt(line, "expected a number after '" + std::string(w) + "'");
                }
                ++i;
            };
            if (w == "type") {
                ++i;  // every numeric type reads the same as text
            } else if (w == "rank") {
                number(rank);
            } else if (w == "shape") {
                number(shape);
            } else if (w == "items") {
                number(items);
            } else if (w == "follows") {
                follows = true;  // "data follows" shortened, as NGL writes it
            } else if (w == "data") {
                if (i + 1 < words.size() && words[i + 1] == "follows") {
                    follows = true;
                    ++i;
                } else {
                    throw context_.failAt(line,
                                          "data in another file or at an offset is not "
                                          "supported (only 'data follows')");
                }
            } else if (w == "binary" || w == "ieee" || w == "msb" || w == "lsb") {
                throw context_.failAt(line, "binary DX data is not supported (only text)");
            } else if (w == "ascii" || w == "text") {
                continue;
            } else {
                throw context_.failAt(line, "unexpected " + quoteToken(w) + " in the array header");
            }
        }
        if (!follows)
            throw context_.failAt(line, "the array header does not end in 'data follows'");
        if (rank == 0) {
            a.components = 1;
        } else if (rank == 1 && shape >= 1 && shape <= 4) {
            a.components = static_cast<int>(shape);
        } else {
            throw context_.failAt(
                line, "rank " + std::to_string(rank) + " shape " + std::to_string(shape) +
                          " is not supported (rank 0, or rank 1 with shape 1 to 4)");
        }
        if (!counts_)
            throw context_.failAt(line, "the array comes before the gridpositions");
        const long long voxels = static_cast<long long>(counts_->x) * counts_->y * counts_->z;
        if (items != voxels) {
            throw context_.failAt(
                line, "items " + std::to_string(items) + " does not match the " +
                          std::to_string(counts_->x) + "x" + std::to_string(counts_->y) + "x" +
                          std::to_string(counts_->z) + " grid (" + std::to_string(voxels) + ")");
        }
        // Checked against the rest of the file (a value takes at least one character) and the
        // allocation limit before anything is allocated for the values.
        SizeClaim claim;
        claim.times(static_cast<std::uint64_t>(items), "items");
        if (a.components > 1) {
            claim.times(static_cast<std::uint64_t>(a.components), "components");
        }
        const std::size_t left = textSize_ - std::min(scanner_.offset(), textSize_);
        checkTextClaim(scanner_, claim.value(), left, context_);
        SizeClaim bytes = claim;
        checkAllocation(bytes.times(sizeof(float), "bytes"), context_);
        a.values.resize(static_cast<std::size_t>(claim.value()));
        readTextValues(scanner_, a.values.size(), a.values.data(), context_);
        arrays_.push_back(std::move(a));
    }

    TextScanner scanner_;
    std::size_t textSize_;
    const VolumeFileContext& context_;
    std::optional<glm::ivec3> counts_;
    std::optional<glm::dvec3> origin_;
    std::vector<glm::dvec3> deltas_;
    std::size_t deltaLine_ = 0;
    std::vector<DxArray> arrays_;
};

}  // namespace

std::shared_ptr<Volume> readOpenDx(const std::string& path, const std::string& field,
                                   const std::string& who) {
    return guardAllocations(path, who, [&] {
        const VolumeFileContext context{path, who};
        const std::string text = context.readText();
        DxParser parser(text, context);
        parser.parse();
        return parser.volume(field);
    });
}

}  // namespace strata
