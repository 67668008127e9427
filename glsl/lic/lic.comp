#version 450 core
// 3D line integral convolution, one invocation per output voxel. Follows the double-precision
// reference modules/algorithm/lic.cpp step for step (its header defines the spaces: vector
// index space, normalised box, output grid); differences are float rounding.
//
// Variants (defines from C++): STRATA_LIC_INTEGRATOR (STRATA_LIC_EULER | STRATA_LIC_RK4),
// STRATA_LIC_KERNEL (STRATA_LIC_BOX | STRATA_LIC_HANN), STRATA_LIC_NORMALIZE (0 | 1).
//
// Interpolation is done here from texelFetch rather than by the texture unit: hardware
// trilinear filtering uses 8-bit fixed-point weights on common GPUs and in llvmpipe, which
// puts an error of about 1/256 of the local vector difference into every integration stage
// and hides the integrators' order of convergence. (texelFetch, not storage buffers: on
// llvmpipe buffer loads were 2.3 times slower.)

#include "lic/lic_constants.h"
#include "util/bindings.h"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

// Index-space vectors divided by their top magnitude (|w| <= 1), non-finite ones zero.
layout(binding = STRATA_TEXTURE_LIC_VECTORS) uniform sampler3D vectors;
layout(binding = STRATA_TEXTURE_LIC_NOISE) uniform sampler3D noise;
// x: LIC intensity, y: speed in data units, z: gain sum(w) / sqrt(sum(w^2)), w: 1 where the
// voxel is not empty (LicRawVoxel in lic.h; the contrast step runs on the CPU after readback).
layout(binding = STRATA_IMAGE_LIC_OUTPUT, rgba32f) uniform writeonly image3D outputVolume;

uniform ivec3 vectorDims;
uniform ivec3 noiseDims;
uniform ivec3 outputDims;
uniform vec3 outputToVector;  // whole vector index = whole output index * outputToVector + outputOffset
uniform vec3 outputOffset;
uniform vec3 outputBase;      // a piece's (data-parallel) first output and vector voxels in the
uniform vec3 vectorBase;      // whole grids; zero for whole volumes
uniform vec3 vectorToUnit;    // normalised box = vector index * vectorToUnit + unitOffset
uniform vec3 unitOffset;
uniform float stepLength;     // index units: the step over LicMetricFrame::stepScale
uniform int steps;            // each way
uniform mat3 scaledToWorld;   // w -> v_world / topSpeed
uniform mat3 metric;          // LicMetricFrame::matrix: normalising divides by |metric * w|
uniform float unnormalizedScale;  // LicMetricFrame::unnormalizedScale
uniform float stallSpeed;     // |v_world| / topSpeed at or below which the flow stalls
uniform float topSpeed;       // data units per scaled unit (clamped to the float range)

// Keeps normalisation away from denormals (kTinySpeed in lic.cpp).
const float kTinySpeed = 1e-20;

const float kPi = 3.14159265358979;

// The grid's box widened by VectorField::kDomainSlack voxels (see lic.h).
const float kDomainSlack = 1e-4;

bool inside(vec3 p) {
    return all(greaterThanEqual(p, vec3(-kDomainSlack))) &&
           all(lessThanEqual(p, vec3(vectorDims - 1) + kDomainSlack));
}

// Lower corner and fraction of the trilinear cell holding p (see cell() in lic.cpp).
void cellOf(vec3 p, ivec3 dims, out ivec3 i0, out ivec3 i1, out vec3 t) {
    i0 = max(min(ivec3(floor(p)), max(dims - 2, ivec3(0))), ivec3(0));
    i1 = min(i0 + 1, dims - 1);
    t = p - vec3(i0);
}

vec3 vectorAt(vec3 pIndex) {
    vec3 p = clamp(pIndex, vec3(0.0), vec3(vectorDims - 1));
    ivec3 a, b;
    vec3 t;
    cellOf(p, vectorDims, a, b, t);
    vec3 s = vec3(1.0) - t;
    vec3 c00 = texelFetch(vectors, ivec3(a.x, a.y, a.z), 0).xyz * s.x +
               texelFetch(vectors, ivec3(b.x, a.y, a.z), 0).xyz * t.x;
    vec3 c10 = texelFetch(vectors, ivec3(a.x, b.y, a.z), 0).xyz * s.x +
               texelFetch(vectors, ivec3(b.x, b.y, a.z), 0).xyz * t.x;
    vec3 c01 = texelFetch(vectors, ivec3(a.x, a.y, b.z), 0).xyz * s.x +
               texelFetch(vectors, ivec3(b.x, a.y, b.z), 0).xyz * t.x;
    vec3 c11 = texelFetch(vectors, ivec3(a.x, b.y, b.z), 0).xyz * s.x +
               texelFetch(vectors, ivec3(b.x, b.y, b.z), 0).xyz * t.x;
    vec3 c0 = c00 * s.y + c10 * t.y;
    vec3 c1 = c01 * s.y + c11 * t.y;
    return c0 * s.z + c1 * t.z;
}

float noiseAt(vec3 pVector) {
    vec3 u = (pVector + vectorBase) * vectorToUnit + unitOffset;
    vec3 last = vec3(noiseDims - 1);
    vec3 q = clamp(u * last, vec3(0.0), last);
    ivec3 a, b;
    vec3 t;
    cellOf(q, noiseDims, a, b, t);
    vec3 s = vec3(1.0) - t;
    float c00 = texelFetch(noise, ivec3(a.x, a.y, a.z), 0).x * s.x +
                texelFetch(noise, ivec3(b.x, a.y, a.z), 0).x * t.x;
    float c10 = texelFetch(noise, ivec3(a.x, b.y, a.z), 0).x * s.x +
                texelFetch(noise, ivec3(b.x, b.y, a.z), 0).x * t.x;
    float c01 = texelFetch(noise, ivec3(a.x, a.y, b.z), 0).x * s.x +
                texelFetch(noise, ivec3(b.x, a.y, b.z), 0).x * t.x;
    float c11 = texelFetch(noise, ivec3(a.x, b.y, b.z), 0).x * s.x +
                texelFetch(noise, ivec3(b.x, b.y, b.z), 0).x * t.x;
    float c0 = c00 * s.y + c10 * t.y;
    float c1 = c01 * s.y + c11 * t.y;
    return c0 * s.z + c1 * t.z;
}

// The integrand at p; false where p is outside or the flow stalls.
bool integrand(vec3 p, out vec3 d) {
    d = vec3(0.0);
    if (!inside(p)) return false;
    vec3 w = vectorAt(p);
    float len = length(w);
    if (!(length(scaledToWorld * w) > stallSpeed) || !(len > kTinySpeed)) return false;
#if STRATA_LIC_NORMALIZE
    d = w / length(metric * w);
#else
    d = unnormalizedScale * w;
#endif
    return true;
}

// One step of signed length h from p; false (step not taken) if a stage or the result fails.
bool advance(vec3 p, float h, out vec3 next) {
    next = p;
    vec3 k1;
    if (!integrand(p, k1)) return false;
#if STRATA_LIC_INTEGRATOR == STRATA_LIC_RK4
    vec3 k2;
    if (!integrand(p + 0.5 * h * k1, k2)) return false;
    vec3 k3;
    if (!integrand(p + 0.5 * h * k2, k3)) return false;
    vec3 k4;
    if (!integrand(p + h * k3, k4)) return false;
    next = p + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
#else
    next = p + h * k1;
#endif
    return inside(next);
}

float kernelWeight(int s) {
#if STRATA_LIC_KERNEL == STRATA_LIC_HANN
    return 0.5 * (1.0 + cos(kPi * float(s) / float(steps + 1)));
#else
    return 1.0;
#endif
}

void main() {
    ivec3 o = ivec3(gl_GlobalInvocationID);
    if (any(greaterThanEqual(o, outputDims))) return;
    // The last output voxel must land on the last vector voxel, not an ulp outside it.
    vec3 p = min((vec3(o) + outputBase) * outputToVector + outputOffset - vectorBase,
                 vec3(vectorDims - 1));

    vec3 w = vectorAt(p);
    float scaledSpeed = length(scaledToWorld * w);
    float speed = scaledSpeed * topSpeed;
    if (!(scaledSpeed > stallSpeed) || !(length(w) > kTinySpeed)) {
        imageStore(outputVolume, o, vec4(0.0, speed, 0.0, 0.0));
        return;
    }

    float weightSum = kernelWeight(0);
    float squareSum = weightSum * weightSum;
    float sum = weightSum * noiseAt(p);
    for (int direction = 0; direction < 2; ++direction) {
        float h = direction == 0 ? stepLength : -stepLength;
        vec3 q = p;
        for (int n = 1; n <= steps; ++n) {
            vec3 next;
            bool moved = advance(q, h, next);
            if (!moved) break;
            q = next;
            float w = kernelWeight(n);
            sum += w * noiseAt(q);
            weightSum += w;
            squareSum += w * w;
        }
    }
    imageStore(outputVolume, o, vec4(sum / weightSum, speed, weightSum / sqrt(squareSum), 1.0));
}
