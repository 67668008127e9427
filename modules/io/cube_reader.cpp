#include "cube_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/limits.h"
#include "reader_support.h"
#include "volume_reader.h"

namespace strata {
namespace {

// The numbers of one header line; throws with `expected` when there are fewer than `minimum`
// or a word is not a number.
std::vector<double> lineNumbers(TextScanner& scanner, std::size_t minimum, std::size_t maximum,
                                const std::string& expected, const VolumeFileContext& context) {
    std::string_view line;
    if (!scanner.nextLine(line)) {
        throw context.failAt(scanner.line() + 1,
                             "the file ends in the header (expected '" + expected + "')");
    }
    const auto words = splitWords(line);
    if (words.size() < minimum || words.size() > maximum) {
        throw context.failAt(scanner.line(), "expected '" + expected + "'");
    }
    std::vector<double> out;
    for (std::string_view w : words) {
        double v;
        if (!parseNumber(w, v)) {
            throw context.failAt(scanner.line(),
                                 "expected '" + expected + "', got " + quoteToken(w));
        }
        out.push_back(v);
    }
    return out;
}

long long wholeNumber(double v, std::size_t line, const std::string& what,
                      const VolumeFileContext& context) {
    if (!(std::abs(v) < 1e15) || v != std::floor(v)) {
        throw context.failAt(line, what + " must be a whole number");
    }
    return static_cast<long long>(v);
}

std::shared_ptr<Volume> readCubeFile(const std::string& path, const std::string& field,
                                     const std::string& who) {
    const VolumeFileContext context{path, who};
    const std::string text = context.readText();
    TextScanner scanner(text);
    std::string_view comment;
    for (int i = 0; i < 2; ++i) {
        if (!scanner.nextLine(comment)) {
            throw context.failAt(scanner.lineAhead(), "the file ends in the two comment lines");
        }
    }

    const auto head = lineNumbers(scanner, 4, 5, "atoms x y z [values per point]", context);
    const std::size_t headLine = scanner.line();
    const long long atoms = wholeNumber(head[0], headLine, "the atom count", context);
    long long perPoint =
        head.size() == 5 ? wholeNumber(head[4], headLine, "the values per point", context) : 1;
    glm::dvec3 origin(head[1], head[2], head[3]);

    glm::ivec3 n;
    glm::dmat3 axes;
    std::size_t axisLine = 0;
    bool originInBohr = true;
    for (int a = 0; a < 3; ++a) {
        const auto axis =
            lineNumbers(scanner, 4, 4, "n x y z (grid points and axis step)", context);
        if (a == 0)
            axisLine = scanner.line();
        const long long count =
            wholeNumber(axis[0], scanner.line(), "the grid point count", context);
        if (count == 0 || count > (1 << 20) || count < -(1 << 20)) {
            throw context.failAt(scanner.line(),
                                 "invalid grid point count " + std::to_string(count));
        }
        n[a] = static_cast<int>(std::llabs(count));
        const double unit = count > 0 ? kBohrInAngstrom : 1.0;
        if (a == 0)
            originInBohr = count > 0;
        axes[a] = glm::dvec3(axis[1], axis[2], axis[3]) * unit;
        if (!(glm::length(axes[a]) > 0.0)) {
            throw context.failAt(scanner.line(),
                                 "grid axis " + std::to_string(a + 1) + " has no length");
        }
    }
    if (originInBohr)
        origin *= kBohrInAngstrom;
    if (static_cast<long long>(n.x) * n.y * n.z > (1LL << 31)) {
        throw context.failAt(axisLine, "a grid of more than 2^31 points is not supported");
    }

    for (long long i = 0; i < std::llabs(atoms); ++i) {
        lineNumbers(scanner, 5, 5, "Z charge x y z (atom " + std::to_string(i + 1) + ")", context);
    }

    // The values the header claims, checked against the rest of the file (a value takes at
    // least one character) and the allocation limit before anything is allocated for them.
    auto checkClaim = [&](long long perPointCount) {
        SizeClaim claim;
        claim.times(static_cast<std::uint64_t>(n.x))
            .times(static_cast<std::uint64_t>(n.y))
            .times(static_cast<std::uint64_t>(n.z), "points");
        if (perPointCount != 1) {
            claim.times(static_cast<std::uint64_t>(perPointCount), "values per point");
        }
        const std::size_t left = text.size() - std::min(scanner.offset(), text.size());
        if (claim.overflows()) {
            throw context.failAt(axisLine,
                                 "header claims " + claim.text() + ", which overflows 64 bits");
        }
        checkTextClaim(scanner, claim.value(), left, context);
        SizeClaim bytes = claim;
        checkAllocation(bytes.times(sizeof(float), "bytes"), context);
    };

    std::vector<std::string> fields;
    if (atoms < 0) {
        // Orbital cubes list their orbitals after the atoms: the count, then the numbers.
        std::string_view token;
        long long count = 0;
        if (!scanner.next(token) || !parseInteger(token, count) || count < 1) {
            throw context.failAt(scanner.line(),
                                 "expected the orbital count (the atom count is "
                                 "negative, so this is an orbital cube)");
        }
        for (long long i = 0; i < count; ++i) {
            long long mo = 0;
            if (!scanner.next(token) || !parseInteger(token, mo)) {
                throw context.failAt(scanner.line(),
                                     "expected " + std::to_string(count) + " orbital numbers");
            }
            fields.push_back("mo" + std::to_string(mo));
        }
        perPoint = count;
        checkClaim(perPoint);
    } else {
        if (perPoint < 1) {
            throw context.failAt(headLine, "invalid values per point " + std::to_string(perPoint));
        }
        checkClaim(perPoint);
        for (long long i = 0; i < perPoint; ++i) {
            fields.push_back(perPoint == 1 ? "values" : "values" + std::to_string(i + 1));
        }
    }
    const std::size_t selected = selectField(fields, field, context);

    const std::size_t points = static_cast<std::size_t>(n.x) * n.y * n.z;
    std::vector<float> values(points * static_cast<std::size_t>(perPoint));
    readTextValues(scanner, values.size(), values.data(), context);
    std::string_view extra;
    if (scanner.next(extra)) {
        throw context.failAt(scanner.line(), "more values than the " + std::to_string(n.x) + "x" +
                                                 std::to_string(n.y) + "x" + std::to_string(n.z) +
                                                 " grid holds (next: " + quoteToken(extra) + ")");
    }

    auto volume = std::make_shared<Volume>();
    volume->dimensions = n;
    volume->components = 1;
    volume->fieldName = fields[selected];
    volume->origin = origin;
    setVolumeAxes(*volume, axes, context, axisLine);
    // The file runs axis 3 fastest; Volume keeps x (axis 1) fastest.
    std::vector<float> voxels(points);
    std::size_t from = selected;
    for (int i = 0; i < n.x; ++i) {
        for (int j = 0; j < n.y; ++j) {
            for (int k = 0; k < n.z; ++k) {
                voxels[(static_cast<std::size_t>(k) * n.y + j) * n.x + i] = values[from];
                from += static_cast<std::size_t>(perPoint);
            }
        }
    }
    volume->format = VoxelFormat::Float32;
    volume->bytes.resize(points * sizeof(float));
    std::memcpy(volume->bytes.data(), voxels.data(), volume->bytes.size());
    finishVolume(*volume, context);
    return volume;
}

}  // namespace

std::shared_ptr<Volume> readCube(const std::string& path, const std::string& field,
                                 const std::string& who) {
    return guardAllocations(path, who, [&] { return readCubeFile(path, field, who); });
}

}  // namespace strata
