#include "streamlines.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/strings.h"

namespace strata {

std::string toString(StreamlineStop stop) {
    switch (stop) {
        case StreamlineStop::Length:
            return "length";
        case StreamlineStop::Domain:
            return "domain";
        case StreamlineStop::Stall:
            return "stall";
        case StreamlineStop::MaxSteps:
            return "maxSteps";
    }
    return "?";
}

namespace {

// |v| without overflow in the squares (vectors of 1e200 and up).
double safeLength(const glm::dvec3& v) {
    const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    if (!(m > 0) || !std::isfinite(m))
        return m > 0 ? m : 0.0;
    return m * glm::length(v / m);
}

// Speed at a world point, or a negative number outside the domain.
double speedAt(const VectorField& field, const glm::dvec3& xWorld) {
    const glm::dvec3 p = field.worldToIndex(xWorld);
    if (!field.contains(p))
        return -1.0;
    return safeLength(field.sampleWorld(p));
}

// The unit direction at x, or why there is none.
bool directionAt(const VectorField& field, double minSpeed, const glm::dvec3& x, glm::dvec3& d,
                 StreamlineStop& stop) {
    const glm::dvec3 p = field.worldToIndex(x);
    if (!field.contains(p)) {
        stop = StreamlineStop::Domain;
        return false;
    }
    const glm::dvec3 v = field.sampleWorld(p);
    const double speed = safeLength(v);
    if (!(speed > minSpeed) || !(speed > 0)) {
        stop = StreamlineStop::Stall;
        return false;
    }
    d = (v / std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}));
    d /= glm::length(d);
    return true;
}

// One classical RK4 step of signed length h from x (whose direction k1 is known).
bool rk4Step(const VectorField& field, double minSpeed, const glm::dvec3& x, const glm::dvec3& k1,
             double h, glm::dvec3& out, StreamlineStop& stop) {
    glm::dvec3 k2, k3, k4;
    if (!directionAt(field, minSpeed, x + 0.5 * h * k1, k2, stop))
        return false;
    if (!directionAt(field, minSpeed, x + 0.5 * h * k2, k3, stop))
        return false;
    if (!directionAt(field, minSpeed, x + h * k3, k4, stop))
        return false;
    out = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    // The end point must be inside too: the next step starts there.
    if (!field.contains(field.worldToIndex(out))) {
        stop = StreamlineStop::Domain;
        return false;
    }
    return true;
}

struct HalfLine {
    std::vector<glm::dvec3> points;  // after the seed
    std::vector<double> speeds;
    double length = 0;
    StreamlineStop stop = StreamlineStop::Length;
};

HalfLine traceHalf(const VectorField& field, const StreamlineParameters& params,
                   const glm::dvec3& seed, double sign) {
    HalfLine line;
    glm::dvec3 x = seed;
    double h = std::clamp(params.initialStep, params.minStep, params.maxStep);
    const double endLength = params.maxLength * (1.0 - 1e-12);
    for (int step = 0; step < params.maxSteps;) {
        if (line.length >= endLength) {
            line.stop = StreamlineStop::Length;
            return line;
        }
        glm::dvec3 k1;
        StreamlineStop why = StreamlineStop::Length;
        if (!directionAt(field, params.minSpeed, x, k1, why)) {
            line.stop = why;
            return line;
        }
        h = std::min(h, params.maxLength - line.length);
        glm::dvec3 whole, middle, halves, k1Middle;
        const bool ok =
            rk4Step(field, params.minSpeed, x, k1, sign * h, whole, why) &&
            rk4Step(field, params.minSpeed, x, k1, sign * 0.5 * h, middle, why) &&
            directionAt(field, params.minSpeed, middle, k1Middle, why) &&
            rk4Step(field, params.minSpeed, middle, k1Middle, sign * 0.5 * h, halves, why);
        const bool canShrink = h > params.minStep * (1.0 + 1e-9);
        if (!ok) {
            // Approach the border (or the still region) in ever smaller steps.
            if (canShrink) {
                h = std::max(params.minStep, 0.5 * h);
                continue;
            }
            line.stop = why;
            return line;
        }
        const double error = glm::length(halves - whole) / 15.0;
        if (error > params.tolerance && canShrink) {
            h = std::max(params.minStep,
                         h * std::max(0.1, 0.9 * std::pow(params.tolerance / error, 0.25)));
            continue;
        }
        x = halves;
        line.length += h;
        line.points.push_back(x);
        line.speeds.push_back(std::max(speedAt(field, x), 0.0));
        ++step;
        const double grow = error > 0 ? 0.9 * std::pow(params.tolerance / error, 0.2) : 5.0;
        h = std::clamp(h * std::min(grow, 5.0), params.minStep, params.maxStep);
    }
    line.stop = StreamlineStop::MaxSteps;
    return line;
}

}  // namespace

Streamline traceStreamline(const VectorField& field, const StreamlineParameters& params,
                           const glm::dvec3& seed, StreamlineDirection direction) {
    Streamline line;
    const double seedSpeed = speedAt(field, seed);
    if (seedSpeed < 0) {
        line.backwardStop = line.forwardStop = StreamlineStop::Domain;
        return line;
    }
    HalfLine backward, forward;
    if (direction != StreamlineDirection::Forward)
        backward = traceHalf(field, params, seed, -1.0);
    if (direction != StreamlineDirection::Backward)
        forward = traceHalf(field, params, seed, 1.0);
    line.points.assign(backward.points.rbegin(), backward.points.rend());
    line.speeds.assign(backward.speeds.rbegin(), backward.speeds.rend());
    line.seedIndex = line.points.size();
    line.points.push_back(seed);
    line.speeds.push_back(seedSpeed);
    line.points.insert(line.points.end(), forward.points.begin(), forward.points.end());
    line.speeds.insert(line.speeds.end(), forward.speeds.begin(), forward.speeds.end());
    line.length = backward.length + forward.length;
    line.backwardStop =
        direction == StreamlineDirection::Forward ? StreamlineStop::Length : backward.stop;
    line.forwardStop =
        direction == StreamlineDirection::Backward ? StreamlineStop::Length : forward.stop;
    return line;
}

std::vector<glm::dvec3> seedsInMask(const VectorField& field, int count, double minSpeed,
                                    SplitMix64& rng, const std::string& who) {
    const glm::ivec3 dims = field.dimensions();
    std::vector<glm::ivec3> mask;
    for (int z = 0; z < dims.z; ++z) {
        for (int y = 0; y < dims.y; ++y) {
            for (int x = 0; x < dims.x; ++x) {
                if (safeLength(field.sampleWorld(glm::dvec3(x, y, z))) > minSpeed)
                    mask.emplace_back(x, y, z);
            }
        }
    }
    if (mask.empty()) {
        throw Error(who + ": no voxel is faster than minSpeed " + formatNumber(minSpeed) +
                    " (top speed " + formatNumber(field.topSpeed()) + ")");
    }
    std::vector<glm::dvec3> seeds;
    seeds.reserve(static_cast<std::size_t>(std::max(count, 0)));
    const glm::dvec3 last = glm::dvec3(dims - 1);
    for (long tries = 0; static_cast<int>(seeds.size()) < count && tries < 1000L * count; ++tries) {
        const glm::ivec3 voxel = mask[rng.below(mask.size())];
        glm::dvec3 p = glm::dvec3(voxel) +
                       glm::dvec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5);
        p = glm::clamp(p, glm::dvec3(0.0), last);
        if (safeLength(field.sampleWorld(p)) > minSpeed)
            seeds.push_back(field.indexToWorld(p));
    }
    return seeds;
}

std::vector<glm::dvec3> seedsOnPlane(const VectorField& field, const glm::dvec3& point,
                                     const glm::dvec3& normal, int count, double minSpeed,
                                     SplitMix64& rng, const std::string& who) {
    const double normalLength = glm::length(normal);
    if (!(normalLength > 0))
        throw Error(who + ": the seed plane's normal is zero");
    const glm::dvec3 n = normal / normalLength;
    // Any unit vector not parallel to n, then an orthonormal basis (u, v) of the plane.
    const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 u = glm::normalize(glm::cross(n, helper));
    const glm::dvec3 v = glm::cross(n, u);

    const glm::dvec3 last = glm::dvec3(field.dimensions() - 1);
    double below = std::numeric_limits<double>::infinity(), above = -below;
    glm::dvec2 lo(std::numeric_limits<double>::infinity()),
        hi(-std::numeric_limits<double>::infinity());
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 c = field.indexToWorld(glm::dvec3(
            (corner & 1) ? last.x : 0, (corner & 2) ? last.y : 0, (corner & 4) ? last.z : 0));
        const double d = glm::dot(c - point, n);
        below = std::min(below, d);
        above = std::max(above, d);
        const glm::dvec2 q(glm::dot(c - point, u), glm::dot(c - point, v));
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    if (below > 0 || above < 0) {
        throw Error(who + ": the seed plane through (" + formatNumber(point.x) + ", " +
                    formatNumber(point.y) + ", " + formatNumber(point.z) + ") with normal (" +
                    formatNumber(normal.x) + ", " + formatNumber(normal.y) + ", " +
                    formatNumber(normal.z) + ") does not cut the volume");
    }
    std::vector<glm::dvec3> seeds;
    for (long tries = 0; static_cast<int>(seeds.size()) < count && tries < 1000L * count; ++tries) {
        const double a = lo.x + (hi.x - lo.x) * rng.uniform();
        const double b = lo.y + (hi.y - lo.y) * rng.uniform();
        const glm::dvec3 x = point + a * u + b * v;
        const double speed = speedAt(field, x);
        if (speed > minSpeed && speed > 0)
            seeds.push_back(x);
    }
    return seeds;
}

Mesh sweepTubes(const std::vector<Streamline>& lines, const TubeParameters& params,
                const std::function<glm::vec4(double speed)>& color) {
    Mesh mesh;
    const int sides = std::max(params.sides, 3);
    const double r = params.radius;
    std::vector<glm::dvec3> points, tangents, normals;
    std::vector<double> speeds;
    for (const Streamline& line : lines) {
        // Drop repeated points: a zero-length segment has no direction.
        points.clear();
        speeds.clear();
        for (std::size_t i = 0; i < line.points.size(); ++i) {
            if (!points.empty() && glm::length(line.points[i] - points.back()) <= 1e-9 * r)
                continue;
            points.push_back(line.points[i]);
            speeds.push_back(line.speeds[i]);
        }
        const std::size_t n = points.size();
        if (n < 2)
            continue;
        tangents.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 d = points[std::min(i + 1, n - 1)] - points[i == 0 ? 0 : i - 1];
            tangents[i] = glm::normalize(d);
        }
        // Rotation-minimising frame by double reflection.
        normals.resize(n);
        const glm::dvec3 t0 = tangents[0];
        const glm::dvec3 helper = std::abs(t0.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        normals[0] = glm::normalize(glm::cross(t0, helper));
        for (std::size_t i = 0; i + 1 < n; ++i) {
            const glm::dvec3 v1 = points[i + 1] - points[i];
            const double c1 = glm::dot(v1, v1);
            const glm::dvec3 rL = normals[i] - (2.0 / c1) * glm::dot(v1, normals[i]) * v1;
            const glm::dvec3 tL = tangents[i] - (2.0 / c1) * glm::dot(v1, tangents[i]) * v1;
            const glm::dvec3 v2 = tangents[i + 1] - tL;
            const double c2 = glm::dot(v2, v2);
            glm::dvec3 next = c2 > 1e-300 ? rL - (2.0 / c2) * glm::dot(v2, rL) * v2 : rL;
            // Re-orthogonalise against rounding drift over long lines.
            next -= glm::dot(next, tangents[i + 1]) * tangents[i + 1];
            normals[i + 1] = glm::normalize(next);
        }

        const auto ringStart = static_cast<unsigned>(mesh.positions.size());
        for (std::size_t i = 0; i < n; ++i) {
            const glm::dvec3 b = glm::cross(tangents[i], normals[i]);
            const glm::vec4 c = color(speeds[i]);
            for (int k = 0; k < sides; ++k) {
                const double angle = 2.0 * std::numbers::pi * k / sides;
                const glm::dvec3 radial = std::cos(angle) * normals[i] + std::sin(angle) * b;
                mesh.positions.emplace_back(points[i] + r * radial);
                mesh.normals.emplace_back(radial);
                mesh.colors.push_back(c);
                mesh.scalars.push_back(static_cast<float>(speeds[i]));
            }
        }
        const auto ring = [&](std::size_t i, int k) {
            return ringStart +
                   static_cast<unsigned>(i * sides + static_cast<std::size_t>((k + sides) % sides));
        };
        for (std::size_t i = 0; i + 1 < n; ++i) {
            for (int k = 0; k < sides; ++k) {
                // Counter-clockwise seen from outside: (normal, binormal, tangent) is right-handed.
                mesh.triangles.push_back({ring(i, k), ring(i, k + 1), ring(i + 1, k + 1)});
                mesh.triangles.push_back({ring(i, k), ring(i + 1, k + 1), ring(i + 1, k)});
            }
        }
        if (params.caps) {
            for (const std::size_t end : {std::size_t{0}, n - 1}) {
                const double outward = end == 0 ? -1.0 : 1.0;
                const glm::vec3 capNormal(outward * tangents[end]);
                const auto centre = static_cast<unsigned>(mesh.positions.size());
                const glm::vec4 c = color(speeds[end]);
                mesh.positions.emplace_back(points[end]);
                for (int k = 0; k < sides; ++k) {
                    const glm::vec3 rim =
                        mesh.positions[ring(end, k)];  // copy: push_back may reallocate
                    mesh.positions.push_back(rim);
                }
                for (int k = 0; k <= sides; ++k) {
                    mesh.normals.push_back(capNormal);
                    mesh.colors.push_back(c);
                    mesh.scalars.push_back(static_cast<float>(speeds[end]));
                }
                for (int k = 0; k < sides; ++k) {
                    const unsigned a = centre + 1 + static_cast<unsigned>(k);
                    const unsigned b = centre + 1 + static_cast<unsigned>((k + 1) % sides);
                    if (outward > 0) {
                        mesh.triangles.push_back({centre, a, b});
                    } else {
                        mesh.triangles.push_back({centre, b, a});
                    }
                }
            }
        }
    }
    return mesh;
}

}  // namespace strata
