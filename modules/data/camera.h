#pragma once

#include <glm/glm.hpp>
#include <string>

namespace strata {

// A look-at camera. Perspective cameras use the vertical field of view; orthographic ones the
// height of the view volume in world units. The clip planes are distances from the eye.
struct Camera {
    enum class Projection { Perspective, Orthographic };

    Projection projection = Projection::Perspective;
    glm::dvec3 from{0.0, 0.0, 5.0};
    glm::dvec3 to{0.0, 0.0, 0.0};
    glm::dvec3 up{0.0, 1.0, 0.0};
    double fovY = 30.0;   // degrees, perspective
    double height = 2.0;  // world units, orthographic
    double nearPlane = 0.1;
    double farPlane = 10000.0;

    bool operator==(const Camera&) const = default;

    glm::dmat4 viewMatrix() const;
    glm::dmat4 projectionMatrix(double aspect) const;
    glm::dvec3 direction() const { return glm::normalize(to - from); }

    // Rotates `from` around `to`: azimuth about `up`, elevation about the camera's right axis
    // (degrees). `up` is kept perpendicular to the view direction.
    void orbit(double azimuthDegrees, double elevationDegrees);
    // Zooms by a factor, as VTK's camera does: > 1 zooms in (`from` moves towards `to`, to
    // 1 / factor of its distance), < 1 out; orthographic cameras divide their height instead.
    void zoom(double factor);
    // Moves both `from` and `to` in the view plane by fractions of the view height.
    void pan(double dx, double dy);

    // Throws Error (prefixed with `who`) for a degenerate camera (from == to, up parallel to the
    // view direction, bad clip planes or field of view).
    void validate(const std::string& who) const;
};

}  // namespace strata
