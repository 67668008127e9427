#pragma once

#include <string>
#include <vector>

#include "camera.h"
#include "core/json_format.h"

namespace strata {

class Network;
class Property;

// A property a camera path animates along with its camera, and its value at every frame.
struct AnimatedProperty {
    Property* property = nullptr;
    std::string path;  // "ID.PROPERTY", for messages
    std::vector<Json> values;
};

// The frames of an animation as `strata run --orbit/--path` renders them, and Python's
// net.orbit() and net.camera_path(): the camera property they move, its camera at every frame,
// and the other properties a camera path animates with their value at every frame. One piece
// of code for both, so a Python orbit is the command line's frame for frame.
struct Animation {
    Property* camera = nullptr;
    std::vector<Camera> cameras;
    std::vector<AnimatedProperty> properties;
};

// `frames` frames orbiting the first FragmentCollector's camera about its target (frame i at
// 360 i / frames degrees). Throws Error "<who> needs a view ..." when no processor has the
// ViewRole.
Animation orbitAnimation(Network& network, int frames, const std::string& who);

// The workspace camera path `name` (key "cameraPaths"): its keyframes interpolated linearly
// over its frames, with the properties it animates (numbers and arrays of numbers linearly,
// rounded for integers; other values hold until the next keyframe). Throws Error naming
// `where` + ".camera" or the keyframe for a bad path; the caller checks that the name exists.
Animation pathAnimation(Network& network, const std::string& name, const std::string& where);

// The value between two keyframes' values a and b at fraction f, as pathAnimation uses it.
Json interpolateValue(const Json& a, const Json& b, double f, bool integer);

}  // namespace strata
