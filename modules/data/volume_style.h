#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>

#include "transfer_function.h"

namespace strata {

// How the ray caster shows a volume. VolumeAppearance attaches one to the volume it passes on;
// HybridCompositor renders a volume without one with VolumeStyle{} and a white ramp over the
// value range (see HybridCompositor's help).
//
// Optical model (emission-absorption): the transfer function's alpha is the opacity of a
// reference length h of material, h = cbrt(|det(indexToWorld)|), the edge of a cube with the
// volume of one voxel cell (the spacing, for isotropic grids). A ray step of length dt then has
//   alpha' = 1 - (1 - alpha)^(opacityScale * dt / h),
// so opacityScale multiplies the extinction, and the step is dt = h / samplingRate.
struct VolumeStyle {
    // Which scalar is sampled: the value of a one-component volume, or for vector volumes the
    // magnitude or one component.
    enum class Scalar { Value, Magnitude, X, Y, Z };

    TransferFunction transferFunction;
    double samplingRate = 2.0;  // ray steps per reference length h
    double opacityScale = 1.0;  // multiplies the optical depth
    bool shading = false;       // Blinn-Phong headlight on the central-difference gradient
    Scalar scalar = Scalar::Value;

    bool operator==(const VolumeStyle&) const = default;
};

inline constexpr std::array<std::string_view, 5> kVolumeScalarNames = {"value", "magnitude", "x",
                                                                       "y", "z"};

inline std::string_view volumeScalarName(VolumeStyle::Scalar scalar) {
    return kVolumeScalarNames[static_cast<std::size_t>(scalar)];
}

// The scalar named `name`, or nothing for unknown names.
inline std::optional<VolumeStyle::Scalar> volumeScalarFromName(std::string_view name) {
    for (std::size_t i = 0; i < kVolumeScalarNames.size(); ++i) {
        if (kVolumeScalarNames[i] == name)
            return static_cast<VolumeStyle::Scalar>(i);
    }
    return std::nullopt;
}

}  // namespace strata
