#include "camera.h"

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "core/strings.h"

namespace strata {

glm::dmat4 Camera::viewMatrix() const {
    return glm::lookAt(from, to, up);
}

glm::dmat4 Camera::projectionMatrix(double aspect) const {
    if (projection == Projection::Perspective) {
        return glm::perspective(glm::radians(fovY), aspect, nearPlane, farPlane);
    }
    const double h = height * 0.5;
    const double w = h * aspect;
    return glm::ortho(-w, w, -h, h, nearPlane, farPlane);
}

void Camera::orbit(double azimuthDegrees, double elevationDegrees) {
    glm::dvec3 offset = from - to;
    const glm::dvec3 upAxis = glm::normalize(up);
    const glm::dmat4 azimuth = glm::rotate(glm::dmat4(1.0), glm::radians(azimuthDegrees), upAxis);
    offset = glm::dvec3(azimuth * glm::dvec4(offset, 0.0));
    const glm::dvec3 right = glm::normalize(glm::cross(-offset, upAxis));
    const glm::dmat4 elevation =
        glm::rotate(glm::dmat4(1.0), glm::radians(elevationDegrees), right);
    offset = glm::dvec3(elevation * glm::dvec4(offset, 0.0));
    from = to + offset;
    up = glm::normalize(glm::cross(right, -offset));
}

void Camera::zoom(double factor) {
    if (projection == Projection::Orthographic) {
        height /= factor;
    } else {
        from = to + (from - to) / factor;
    }
}

void Camera::pan(double dx, double dy) {
    const glm::dvec3 dir = direction();
    const glm::dvec3 right = glm::normalize(glm::cross(dir, up));
    const glm::dvec3 trueUp = glm::cross(right, dir);
    const double viewHeight = projection == Projection::Orthographic
                                  ? height
                                  : 2.0 * glm::length(to - from) * std::tan(glm::radians(fovY) / 2);
    const glm::dvec3 shift = (right * dx + trueUp * dy) * viewHeight;
    from += shift;
    to += shift;
}

void Camera::validate(const std::string& who) const {
    const double distance = glm::length(to - from);
    if (!(distance > 0))
        throw Error(who + ": camera 'from' and 'to' are the same point");
    const double parallel = std::abs(glm::dot(glm::normalize(up), (to - from) / distance));
    if (!(glm::length(up) > 0) || parallel > 1.0 - 1e-9) {
        throw Error(who + ": camera 'up' is zero or parallel to the view direction");
    }
    if (!(nearPlane > 0 && farPlane > nearPlane)) {
        throw Error(who + ": camera clip planes need 0 < near < far (near " +
                    formatNumber(nearPlane) + ", far " + formatNumber(farPlane) + ")");
    }
    if (projection == Projection::Perspective && !(fovY > 0 && fovY < 180)) {
        throw Error(who + ": camera fovY " + formatNumber(fovY) + " is outside (0, 180) degrees");
    }
    if (projection == Projection::Orthographic && !(height > 0)) {
        throw Error(who + ": orthographic camera height must be positive");
    }
}

}  // namespace strata
