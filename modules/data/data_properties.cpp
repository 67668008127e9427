#include "data_properties.h"

#include "color_maps.h"
#include "core/strings.h"

namespace strata {

Json PropertyTraits<Camera>::toJson(const Camera& c) {
    Json j;
    j["projection"] =
        c.projection == Camera::Projection::Perspective ? "perspective" : "orthographic";
    j["from"] = PropertyTraits<glm::dvec3>::toJson(c.from);
    j["to"] = PropertyTraits<glm::dvec3>::toJson(c.to);
    j["up"] = PropertyTraits<glm::dvec3>::toJson(c.up);
    if (c.projection == Camera::Projection::Perspective) {
        j["fovY"] = c.fovY;
    } else {
        j["height"] = c.height;
    }
    j["near"] = c.nearPlane;
    j["far"] = c.farPlane;
    return j;
}

Camera PropertyTraits<Camera>::fromJson(const Json& j, const std::string& where) {
    if (!j.is_object())
        throw Error(where + ": expected a camera object, got " + describeJsonValue(j));
    static const std::vector<std::string> keys = {"projection", "from",   "to",   "up",
                                                  "fovY",       "height", "near", "far"};
    Camera c;
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string at = where + "." + it.key();
        const std::string& key = it.key();
        if (key == "projection") {
            const std::string p = PropertyTraits<std::string>::fromJson(*it, at);
            if (p == "perspective") {
                c.projection = Camera::Projection::Perspective;
            } else if (p == "orthographic") {
                c.projection = Camera::Projection::Orthographic;
            } else {
                throw Error(at + ": '" + p + "' is not one of perspective, orthographic");
            }
        } else if (key == "from") {
            c.from = PropertyTraits<glm::dvec3>::fromJson(*it, at);
        } else if (key == "to") {
            c.to = PropertyTraits<glm::dvec3>::fromJson(*it, at);
        } else if (key == "up") {
            c.up = PropertyTraits<glm::dvec3>::fromJson(*it, at);
        } else if (key == "fovY") {
            c.fovY = PropertyTraits<double>::fromJson(*it, at);
        } else if (key == "height") {
            c.height = PropertyTraits<double>::fromJson(*it, at);
        } else if (key == "near") {
            c.nearPlane = PropertyTraits<double>::fromJson(*it, at);
        } else if (key == "far") {
            c.farPlane = PropertyTraits<double>::fromJson(*it, at);
        } else {
            throw Error(where + ": unknown camera key '" + key + "'" + didYouMean(key, keys) +
                        " (allowed: " + joinList(keys) + ")");
        }
    }
    return c;
}

Json PropertyTraits<TransferFunction>::toJson(const TransferFunction& tf) {
    Json j;
    if (!tf.preset.empty()) {
        j["preset"] = tf.preset;
        j["range"] = PropertyTraits<glm::dvec2>::toJson(tf.range);
        if (!tf.alpha.empty()) {
            Json alpha = Json::array();
            for (const auto& a : tf.alpha)
                alpha.push_back({a.x, a.y});
            j["alpha"] = std::move(alpha);
        }
        return j;
    }
    j["range"] = PropertyTraits<glm::dvec2>::toJson(tf.range);
    Json points = Json::array();
    for (const auto& p : tf.points) {
        points.push_back({p.value, p.color.r, p.color.g, p.color.b, p.color.a});
    }
    j["points"] = std::move(points);
    return j;
}

TransferFunction PropertyTraits<TransferFunction>::fromJson(const Json& j,
                                                            const std::string& where) {
    if (!j.is_object()) {
        throw Error(where + ": expected a transfer function object, got " + describeJsonValue(j));
    }
    TransferFunction tf;
    if (j.contains("preset")) {
        // A named colour map over the range, with opacity points (or one opacity).
        const std::string name =
            PropertyTraits<std::string>::fromJson(j["preset"], where + ".preset");
        if (!isColorMap(name)) {
            std::string known;
            for (const auto& n : colorMapNames())
                known += (known.empty() ? "" : ", ") + n;
            throw Error(where + ".preset: unknown colour map '" + name + "' (known: " + known +
                        ")");
        }
        glm::dvec2 range{0.0, 1.0};
        std::vector<glm::dvec2> alpha;
        for (auto it = j.begin(); it != j.end(); ++it) {
            const std::string at = where + "." + it.key();
            if (it.key() == "preset") {
            } else if (it.key() == "range") {
                range = PropertyTraits<glm::dvec2>::fromJson(*it, at);
            } else if (it.key() == "alpha") {
                if (it->is_number()) {
                    const double a = PropertyTraits<double>::fromJson(*it, at);
                    alpha = {{range.x, a}};
                } else if (it->is_array()) {
                    for (std::size_t i = 0; i < it->size(); ++i) {
                        alpha.push_back(PropertyTraits<glm::dvec2>::fromJson(
                            (*it)[i], at + "[" + std::to_string(i) + "]"));
                    }
                } else {
                    throw Error(at + ": expected an opacity or an array of [value, opacity], got " +
                                describeJsonValue(*it));
                }
            } else {
                throw Error(where + ": unknown transfer function key '" + it.key() +
                            "' (with a preset: preset, range, alpha)");
            }
        }
        // A single opacity holds over the whole range, wherever it was read.
        if (alpha.size() == 1)
            alpha[0].x = range.x;
        for (std::size_t i = 1; i < alpha.size(); ++i) {
            if (alpha[i].x < alpha[i - 1].x)
                throw Error(where + ".alpha: values must ascend (point " + std::to_string(i) + ")");
        }
        for (std::size_t i = 0; i < alpha.size(); ++i) {
            if (!(alpha[i].y >= 0.0 && alpha[i].y <= 1.0))
                throw Error(where + ".alpha[" + std::to_string(i) + "]: opacity outside [0, 1]");
        }
        return colorMapTransferFunction(name, range, alpha);
    }
    for (auto it = j.begin(); it != j.end(); ++it) {
        const std::string at = where + "." + it.key();
        if (it.key() == "range") {
            tf.range = PropertyTraits<glm::dvec2>::fromJson(*it, at);
        } else if (it.key() == "points") {
            if (!it->is_array())
                throw Error(at + ": expected an array of [value, r, g, b, a], got " +
                            describeJsonValue(*it));
            for (std::size_t i = 0; i < it->size(); ++i) {
                const std::string pointAt = at + "[" + std::to_string(i) + "]";
                const Json& point = (*it)[i];
                if (!point.is_array() || point.size() != 5) {
                    throw Error(pointAt + ": expected [value, r, g, b, a], got " +
                                describeJsonValue(point));
                }
                double v[5];
                for (std::size_t k = 0; k < 5; ++k) {
                    v[k] = PropertyTraits<double>::fromJson(
                        point[k], pointAt + "[" + std::to_string(k) + "]");
                }
                tf.points.push_back({v[0], glm::dvec4(v[1], v[2], v[3], v[4])});
            }
        } else {
            throw Error(where + ": unknown transfer function key '" + it.key() +
                        "' (allowed: range, points; or preset, range, alpha)");
        }
    }
    return tf;
}

}  // namespace strata
