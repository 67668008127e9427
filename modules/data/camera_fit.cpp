#include "camera_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

namespace strata {
namespace {

std::array<glm::dvec3, 8> corners(const Bounds& b) {
    std::array<glm::dvec3, 8> c;
    for (int i = 0; i < 8; ++i) {
        c[i] = {i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z};
    }
    return c;
}

}  // namespace

Camera fitCamera(const Camera& camera, const Bounds& bounds, double aspect, double margin) {
    if (bounds.empty())
        return camera;
    const glm::dvec3 dir = camera.direction();
    const glm::dvec3 right = glm::normalize(glm::cross(dir, camera.up));
    const glm::dvec3 up = glm::cross(right, dir);
    const glm::dvec3 centre = bounds.center();
    const double grow = 1.0 + margin;
    Camera fitted = camera;
    // A box of zero size still needs a view of some size.
    const double radius = std::max(0.5 * glm::length(bounds.size()), 1e-6);
    double nearest = std::numeric_limits<double>::infinity(), farthest = 0.0;
    if (camera.projection == Camera::Projection::Perspective) {
        const double tanY = std::tan(glm::radians(camera.fovY) * 0.5) / grow;
        const double tanX = tanY * aspect;
        // A corner q (relative to the centre) at depth D + q.dir from an eye at distance D is
        // inside when |q.right| <= (D + q.dir) tanX and |q.up| <= (D + q.dir) tanY.
        double distance = 0.0;
        for (const glm::dvec3& p : corners(bounds)) {
            const glm::dvec3 q = p - centre;
            const double along = glm::dot(q, dir);
            // ... and in front of the eye (a wide field of view could put a near corner
            // behind it).
            distance = std::max({distance, std::abs(glm::dot(q, right)) / tanX - along,
                                 std::abs(glm::dot(q, up)) / tanY - along, 0.01 * radius - along});
        }
        distance = std::max(distance, 1e-6);
        fitted.to = centre;
        fitted.from = centre - dir * distance;
        for (const glm::dvec3& p : corners(bounds)) {
            const double depth = glm::dot(p - fitted.from, dir);
            nearest = std::min(nearest, depth);
            farthest = std::max(farthest, depth);
        }
    } else {
        double halfHeight = 0.0;
        for (const glm::dvec3& p : corners(bounds)) {
            const glm::dvec3 q = p - centre;
            halfHeight = std::max(
                {halfHeight, std::abs(glm::dot(q, up)), std::abs(glm::dot(q, right)) / aspect});
        }
        fitted.height = std::max(2.0 * halfHeight * grow, 1e-6);
        fitted.to = centre;
        fitted.from = centre - dir * (2.0 * radius);
        nearest = radius;
        farthest = 3.0 * radius;
    }
    // Clip planes around the box with room to spare; the camera's own are kept where they
    // already hold it.
    fitted.nearPlane = std::min(camera.nearPlane, 0.5 * nearest);
    if (!(fitted.nearPlane > 0))
        fitted.nearPlane = 1e-3 * radius;
    fitted.farPlane = std::max(camera.farPlane, 2.0 * farthest);
    return fitted;
}

bool boundsInView(const Camera& camera, const Bounds& bounds, double aspect) {
    if (bounds.empty())
        return false;
    const glm::dmat4 clip = camera.projectionMatrix(aspect) * camera.viewMatrix();
    const auto points = corners(bounds);
    // For each of the six clip planes (-w <= x, y, z <= w), all corners outside means outside.
    for (int axis = 0; axis < 3; ++axis) {
        for (const double sign : {-1.0, 1.0}) {
            bool allOutside = true;
            for (const glm::dvec3& p : points) {
                const glm::dvec4 c = clip * glm::dvec4(p, 1.0);
                if (sign * c[axis] <= c.w) {
                    allOutside = false;
                    break;
                }
            }
            if (allOutside)
                return false;
        }
    }
    return true;
}

std::vector<glm::dvec2> screenOutline(const Camera& camera, const Bounds& bounds, glm::ivec2 size) {
    if (bounds.empty() || size.x <= 0 || size.y <= 0)
        return {};
    const glm::dmat4 toClip =
        camera.projectionMatrix(double(size.x) / double(size.y)) * camera.viewMatrix();
    std::vector<glm::dvec2> points;
    for (int i = 0; i < 8; ++i) {
        const glm::dvec3 corner((i & 1) ? bounds.max.x : bounds.min.x,
                                (i & 2) ? bounds.max.y : bounds.min.y,
                                (i & 4) ? bounds.max.z : bounds.min.z);
        const glm::dvec4 clip = toClip * glm::dvec4(corner, 1.0);
        if (!(clip.w > 1e-12))
            return {};
        const glm::dvec2 ndc(clip.x / clip.w, clip.y / clip.w);
        points.push_back({(ndc.x + 1.0) * 0.5 * size.x, (1.0 - ndc.y) * 0.5 * size.y});
    }
    // Andrew's monotone chain: a handful of points, no library needed.
    std::sort(points.begin(), points.end(), [](const glm::dvec2& a, const glm::dvec2& b) {
        return a.x < b.x || (a.x == b.x && a.y < b.y);
    });
    const auto cross = [](glm::dvec2 o, glm::dvec2 a, glm::dvec2 b) {
        return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
    };
    std::vector<glm::dvec2> hull(2 * points.size());
    std::size_t k = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        while (k >= 2 && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0)
            --k;
        hull[k++] = points[i];
    }
    for (std::size_t i = points.size() - 1, lower = k + 1; i-- > 0;) {
        while (k >= lower && cross(hull[k - 2], hull[k - 1], points[i]) <= 0.0)
            --k;
        hull[k++] = points[i];
    }
    hull.resize(k > 1 ? k - 1 : k);
    return hull;
}

bool rectangleMeetsOutline(glm::dvec2 min, glm::dvec2 max, const std::vector<glm::dvec2>& outline) {
    if (outline.empty())
        return false;
    // Separating axes: the rectangle's two and every edge normal of the outline.
    glm::dvec2 lo = outline.front(), hi = outline.front();
    for (const glm::dvec2& p : outline) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    if (hi.x < min.x || lo.x > max.x || hi.y < min.y || lo.y > max.y)
        return false;
    const glm::dvec2 corners[4] = {min, {max.x, min.y}, max, {min.x, max.y}};
    for (std::size_t i = 0; i < outline.size(); ++i) {
        const glm::dvec2 a = outline[i], b = outline[(i + 1) % outline.size()];
        const glm::dvec2 normal(b.y - a.y, a.x - b.x);
        double polygonLow = std::numeric_limits<double>::infinity(), polygonHigh = -polygonLow;
        for (const glm::dvec2& p : outline) {
            polygonLow = std::min(polygonLow, glm::dot(normal, p));
            polygonHigh = std::max(polygonHigh, glm::dot(normal, p));
        }
        double rectLow = std::numeric_limits<double>::infinity(), rectHigh = -rectLow;
        for (const glm::dvec2& c : corners) {
            rectLow = std::min(rectLow, glm::dot(normal, c));
            rectHigh = std::max(rectHigh, glm::dot(normal, c));
        }
        if (rectHigh < polygonLow || rectLow > polygonHigh)
            return false;
    }
    return true;
}

}  // namespace strata
