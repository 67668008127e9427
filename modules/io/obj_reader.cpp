#include "obj_reader.h"

#include <charconv>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "text_scanner.h"

namespace strata {
namespace {

struct Corner {
    long long position = 0;  // 0-based after resolving; -1: absent
    long long normal = -1;
};

struct Face {
    std::vector<Corner> corners;
    int line = 0;
};

Error lineError(int line, const std::string& what) {
    return Error("line " + std::to_string(line) + ": " + what);
}

std::vector<float> readFloats(std::istringstream& words, int line, const std::string& statement) {
    std::vector<float> values;
    std::string word;
    while (words >> word) {
        float v = 0;
        // from_chars rejects the leading '+' that some exporters write.
        const char* begin = word.data() + (word.size() > 1 && word[0] == '+' ? 1 : 0);
        const auto [end, ec] = std::from_chars(begin, word.data() + word.size(), v);
        if (ec != std::errc() || end != word.data() + word.size()) {
            throw lineError(line, "cannot parse '" + word + "' in '" + statement + "'");
        }
        values.push_back(v);
    }
    return values;
}

// OBJ indices start at 1; negative ones count back from the last element defined so far.
long long resolveIndex(const std::string& text, std::size_t definedSoFar, int line) {
    long long index = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), index);
    if (ec != std::errc() || end != text.data() + text.size() || index == 0) {
        throw lineError(line, "invalid index '" + text + "'");
    }
    return index > 0 ? index - 1 : static_cast<long long>(definedSoFar) + index;
}

}  // namespace

ObjData readObjFile(const std::string& path) {
    // OBJ has no counts to check; what it makes is proportional to its length, which the
    // allocation limit bounds (TextScanner::readFile also refuses anything but a regular file).
    std::istringstream in(TextScanner::readFile(path));
    std::vector<glm::vec3> positions, normals, colors;
    std::vector<Face> faces;
    std::size_t lineCount = 0, pointCount = 0;
    std::string text;
    int line = 0;
    while (std::getline(in, text)) {
        ++line;
        if (const auto hash = text.find('#'); hash != std::string::npos) {
            text.resize(hash);
        }
        std::istringstream words(text);
        std::string keyword;
        if (!(words >> keyword)) {
            continue;
        }
        if (keyword == "v") {
            const auto v = readFloats(words, line, text);
            // x y z, x y z w, or x y z r g b (with an optional fourth colour value).
            if (v.size() < 3 || v.size() == 5 || v.size() > 7) {
                throw lineError(line,
                                "expected 'v x y z [w]' or 'v x y z r g b', got '" + text + "'");
            }
            positions.emplace_back(v[0], v[1], v[2]);
            if (v.size() >= 6) {
                colors.resize(positions.size() - 1, glm::vec3(1.0f));
                colors.emplace_back(v[3], v[4], v[5]);
            }
        } else if (keyword == "vn") {
            const auto n = readFloats(words, line, text);
            if (n.size() != 3) {
                throw lineError(line, "expected 'vn x y z', got '" + text + "'");
            }
            normals.emplace_back(n[0], n[1], n[2]);
        } else if (keyword == "f") {
            Face face;
            face.line = line;
            std::string token;
            while (words >> token) {
                // v, v/vt, v//vn or v/vt/vn
                const auto slash1 = token.find('/');
                Corner corner;
                corner.position = resolveIndex(token.substr(0, slash1), positions.size(), line);
                if (slash1 != std::string::npos) {
                    const auto slash2 = token.find('/', slash1 + 1);
                    if (slash2 != std::string::npos && slash2 + 1 < token.size()) {
                        corner.normal =
                            resolveIndex(token.substr(slash2 + 1), normals.size(), line);
                    }
                }
                face.corners.push_back(corner);
            }
            if (face.corners.size() < 3) {
                throw lineError(line, "a face needs at least 3 vertices, got '" + text + "'");
            }
            faces.push_back(std::move(face));
        } else if (keyword == "l") {
            ++lineCount;
        } else if (keyword == "p") {
            ++pointCount;
        }
        // vt, vp, g, o, s, usemtl, mtllib and the free-form statements carry nothing a Mesh holds.
    }
    if (in.bad()) {
        throw Error("read error");
    }
    if (!colors.empty()) {
        colors.resize(positions.size(), glm::vec3(1.0f));
    }

    bool cornersHaveNormals = !faces.empty();
    for (const auto& face : faces) {
        for (const auto& c : face.corners) {
            if (c.position < 0 || c.position >= static_cast<long long>(positions.size())) {
                throw lineError(face.line,
                                "face refers to vertex " + std::to_string(c.position + 1) +
                                    ", but the file has " + std::to_string(positions.size()));
            }
            if (c.normal >= static_cast<long long>(normals.size())) {
                throw lineError(face.line, "face refers to normal " + std::to_string(c.normal + 1) +
                                               ", but the file has " +
                                               std::to_string(normals.size()));
            }
            cornersHaveNormals = cornersHaveNormals && c.normal >= 0;
        }
    }

    ObjData out;
    out.lineCount = lineCount;
    out.pointCount = pointCount;
    if (!cornersHaveNormals) {
        out.positions = std::move(positions);
        out.colors = std::move(colors);
        for (const auto& face : faces) {
            auto& polygon = out.polygons.emplace_back();
            for (const auto& c : face.corners) {
                polygon.push_back(static_cast<std::uint32_t>(c.position));
            }
        }
        return out;
    }
    std::unordered_map<std::uint64_t, std::uint32_t> vertexOf;
    for (const auto& face : faces) {
        auto& polygon = out.polygons.emplace_back();
        for (const auto& c : face.corners) {
            const std::uint64_t key = (static_cast<std::uint64_t>(c.position) << 32) |
                                      static_cast<std::uint64_t>(c.normal);
            auto [it, inserted] =
                vertexOf.try_emplace(key, static_cast<std::uint32_t>(out.positions.size()));
            if (inserted) {
                out.positions.push_back(positions[c.position]);
                out.normals.push_back(normals[c.normal]);
                if (!colors.empty()) {
                    out.colors.push_back(colors[c.position]);
                }
            }
            polygon.push_back(it->second);
        }
    }
    return out;
}

}  // namespace strata
