#pragma once

#include <functional>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "algorithm/lic.h"
#include "algorithm/noise.h"
#include "data/mesh.h"

// Stream lines of a steady vector volume and the tubes swept along them (StreamTubes).
//
// Stream lines are integral curves of the direction field, dx/ds = v(x) / |v(x)|, in world
// coordinates, parametrised by arc length s. The integrator is classical RK4 with step doubling:
// each step is taken once with h and twice with h/2; the difference, divided by 15 (2^4 - 1),
// estimates the local error of the two-half-step result, which is the one kept (no Richardson
// extrapolation, so the method stays RK4). The step then grows or shrinks towards the tolerance
// as in Numerical Recipes (2nd ed., 16.2), within [minStep, maxStep].

namespace strata {

struct StreamlineParameters {
    double maxLength = 100.0;  // arc length per direction, world units
    double tolerance = 1e-3;   // local error per step, world units
    double initialStep = 0.5;  // world units
    double minStep = 1e-3;     // world units; also how close a line gets to the domain border
    double maxStep = 1.0;      // world units
    double minSpeed = 0.0;     // data units; lines end where |v| is at or below it
    int maxSteps = 100000;     // per direction, a safety net
};

enum class StreamlineStop { Length, Domain, Stall, MaxSteps };
std::string toString(StreamlineStop stop);

enum class StreamlineDirection { Forward, Backward, Both };

struct Streamline {
    std::vector<glm::dvec3> points;  // world, from the backward end to the forward end
    std::vector<double> speeds;      // |v| at each point, data units
    std::size_t seedIndex = 0;       // where the seed is in `points`
    double length = 0;               // arc length integrated, both directions
    StreamlineStop backwardStop = StreamlineStop::Length;
    StreamlineStop forwardStop = StreamlineStop::Length;
};

// One stream line through `seed` (world). A seed outside the domain or where the flow stalls
// gives a line of that single point (or none: empty points when outside).
Streamline traceStreamline(const VectorField& field, const StreamlineParameters& params,
                           const glm::dvec3& seedWorld, StreamlineDirection direction);

// Seeds uniformly distributed over the mask |v| > minSpeed: a random mask voxel, then a random
// point in the voxel's cell around it, kept if it is inside the domain and still above minSpeed.
// Throws Error "<who>: ..." with the top speed when no voxel is above minSpeed.
std::vector<glm::dvec3> seedsInMask(const VectorField& field, int count, double minSpeed,
                                    SplitMix64& rng, const std::string& who);

// Seeds uniformly distributed over the part of the plane (point, normal; world) inside the
// volume where |v| > minSpeed. Throws Error "<who>: ..." when the plane misses the volume's box
// or the normal is zero. Fewer than `count` seeds come back when the flow on the plane is
// mostly below minSpeed (after 1000 tries per seed).
std::vector<glm::dvec3> seedsOnPlane(const VectorField& field, const glm::dvec3& pointWorld,
                                     const glm::dvec3& normalWorld, int count, double minSpeed,
                                     SplitMix64& rng, const std::string& who);

struct TubeParameters {
    double radius = 0.25;  // world units
    int sides = 8;         // vertices around a ring (>= 3)
    bool caps = true;      // flat discs at both ends, so each tube is a closed surface
};

// Tubes along the lines: rings of `sides` vertices swept with rotation-minimising frames
// (double reflection, Wang et al. 2008, so the tube does not twist), smooth radial normals,
// flat caps with their own vertices. Vertex colours are color(speed); mesh scalars hold the
// speed. Lines with fewer than two distinct points give no tube.
Mesh sweepTubes(const std::vector<Streamline>& lines, const TubeParameters& params,
                const std::function<glm::vec4(double speed)>& color);

}  // namespace strata
