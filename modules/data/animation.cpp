#include "animation.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/network.h"
#include "data_properties.h"
#include "roles.h"

namespace strata {

Json interpolateValue(const Json& a, const Json& b, double f, bool integer) {
    const auto number = [&](double x, double y) {
        const double v = x + (y - x) * f;
        return integer ? Json(static_cast<std::int64_t>(std::llround(v))) : Json(v);
    };
    if (a.is_number() && b.is_number())
        return number(a.get<double>(), b.get<double>());
    if (a.is_array() && b.is_array() && a.size() == b.size() && !a.empty()) {
        Json out = Json::array();
        for (std::size_t i = 0; i < a.size(); ++i) {
            if (!a[i].is_number() || !b[i].is_number())
                return a;
            out.push_back(number(a[i].get<double>(), b[i].get<double>()));
        }
        return out;
    }
    return a;
}

Animation orbitAnimation(Network& network, int frames, const std::string& who) {
    Animation animation;
    const std::vector<ViewRole*> views = processorsWithRole<ViewRole>(network);
    if (views.empty())
        throw Error(who + " needs a view to turn (a FragmentCollector)");
    CameraProperty& camera = views.front()->cameraProperty();
    animation.camera = &camera;
    const Camera base = camera.get();
    for (int i = 0; i < frames; ++i) {
        Camera c = base;
        c.orbit(360.0 * i / frames, 0.0);
        animation.cameras.push_back(c);
    }
    return animation;
}

Animation pathAnimation(Network& network, const std::string& name, const std::string& where) {
    Animation animation;
    const Json& path = network.cameraPaths().at(name);
    animation.camera = &network.property(path["camera"].get<std::string>());
    if (animation.camera->typeName() != "camera") {
        throw Error(where + ".camera: '" + path["camera"].get<std::string>() + "' is a " +
                    animation.camera->typeName() + " property, not a camera");
    }
    std::vector<Camera> keys;
    for (std::size_t i = 0; i < path["keyframes"].size(); ++i) {
        const std::string at = where + ".keyframes[" + std::to_string(i) + "]";
        keys.push_back(PropertyTraits<Camera>::fromJson(path["keyframes"][i], at));
        keys.back().validate(at);
    }
    if (path.contains("properties")) {
        for (auto it = path["properties"].begin(); it != path["properties"].end(); ++it)
            animation.properties.push_back({&network.property(it.key()), it.key(), {}});
    }
    const int frames = path["frames"].get<int>();
    for (int i = 0; i < frames; ++i) {
        const double t = frames > 1 ? double(i) / (frames - 1) * double(keys.size() - 1) : 0.0;
        const std::size_t k = std::min(static_cast<std::size_t>(t), keys.size() - 1);
        const std::size_t k1 = std::min(k + 1, keys.size() - 1);
        const double f = t - double(k);
        for (AnimatedProperty& a : animation.properties) {
            const Json& values = path["properties"][a.path];
            a.values.push_back(
                interpolateValue(values[k], values[k1], f, a.property->typeName() == "int"));
        }
        Camera c = keys[k];
        c.from = glm::mix(keys[k].from, keys[k1].from, f);
        c.to = glm::mix(keys[k].to, keys[k1].to, f);
        c.up = glm::normalize(glm::mix(keys[k].up, keys[k1].up, f));
        c.fovY = glm::mix(keys[k].fovY, keys[k1].fovY, f);
        c.height = glm::mix(keys[k].height, keys[k1].height, f);
        animation.cameras.push_back(c);
    }
    return animation;
}

}  // namespace strata
