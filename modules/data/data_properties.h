#pragma once

#include "camera.h"
#include "core/property.h"
#include "transfer_function.h"

namespace strata {

// Camera JSON: {"projection": "perspective"|"orthographic", "from": [x,y,z], "to": [...],
// "up": [...], "fovY": degrees, "height": world units, "near": d, "far": d}. Keys may be left
// out (they keep their defaults); unknown keys are errors.
template <>
struct PropertyTraits<Camera> {
    static std::string typeName() { return "camera"; }
    static Json toJson(const Camera& camera);
    static Camera fromJson(const Json& j, const std::string& where);
};

// Transfer function JSON: {"range": [min, max], "points": [[value, r, g, b, a], ...]}.
template <>
struct PropertyTraits<TransferFunction> {
    static std::string typeName() { return "transferFunction"; }
    static Json toJson(const TransferFunction& tf);
    static TransferFunction fromJson(const Json& j, const std::string& where);
};

class CameraProperty : public ValueProperty<Camera> {
public:
    using ValueProperty<Camera>::ValueProperty;

protected:
    void validate(const Camera& camera, const std::string& where) const override {
        camera.validate(where);
    }
};

class TransferFunctionProperty : public ValueProperty<TransferFunction> {
public:
    using ValueProperty<TransferFunction>::ValueProperty;

protected:
    void validate(const TransferFunction& tf, const std::string& where) const override {
        tf.validate(where);
    }
};

}  // namespace strata
