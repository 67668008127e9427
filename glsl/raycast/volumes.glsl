// The volumes of one resolve pass: their parameters, textures and empty-space bricks, the
// pixel's view ray, ray-box intersection in each volume's index frame, and classification
// (transfer function, NaN handling, gradient shading). The merge with the fragments is in
// glsl/raycast/merge.glsl. Needs STRATA_VOLUMES (1 to STRATA_MAX_VOLUMES) from C++.
//
// Index space: voxel (i, j, k) sits at index point (i, j, k); world = indexToWorld * index.
// The texture coordinate of an index point is (index + 0.5) / dimensions, so index 0 is the
// centre of the first texel. A volume spans the index box [0, dims - 1] (the box of its sample
// points, like Volume::worldBounds); an axis with a single sample spans [-0.5, 0.5] instead, so
// that a one-voxel-thick volume shows as a slab one spacing thick.

#include "mesh/shading.glsl"
#include "raycast/opacity.glsl"
#include "raycast/raycast_constants.h"
#include "util/bindings.h"
#include "util/clip_box.glsl"
#include "util/ray.glsl"

#if STRATA_VOLUMES < 1 || STRATA_VOLUMES > STRATA_MAX_VOLUMES
#error "STRATA_VOLUMES must be 1 to STRATA_MAX_VOLUMES"
#endif

// std140, every member 16-byte aligned; the C++ mirror is VolumeParamsGpu in
// modules/render/volume_raycaster.cpp.
struct VolumeParams {
    mat4 worldToIndex;  // affine: world point -> index point
    vec4 boxMin;        // xyz: index box; w: ray step (world units)
    vec4 boxMax;        // xyz: index box; w: optical-depth scale, opacityScale / reference length
    vec4 invDims;       // xyz: 1 / dimensions; w: transfer-function row (texture v)
    vec4 lookup;        // x: value at the table's start; y: 1 / (range end - start)
    uvec4 bricks;       // xyz: bricks per axis; w: this volume's first occupancy texel
    uvec4 flags;        // x: shading on; y: the texture's g channel says which voxels are finite
    vec4 occupiedMin;   // xyz: index box of the non-empty bricks (empty box: none)
    vec4 occupiedMax;
    // flags.z != 0: one brick of a split volume. Its events (boxMin, boxMax) are the whole
    // volume's, so a shared face splits no step, and a step samples it only where the midpoint
    // lies in its own box [ownMin, ownMax) (outer faces pushed out by one, so the volume's own
    // box decides there).
    vec4 ownMin;
    vec4 ownMax;
};

layout(std140, binding = STRATA_UNIFORMS_VOLUMES) uniform VolumeBlock {
    VolumeParams volumeParams[STRATA_VOLUMES];
};
layout(binding = STRATA_TEXTURE_TRANSFER_FUNCTIONS) uniform sampler2D transferFunctions;
layout(binding = STRATA_TEXTURE_VOLUMES) uniform sampler3D volumeTextures[STRATA_VOLUMES];
layout(binding = STRATA_TEXTURE_VOLUME_OCCUPANCY) uniform usampler2D volumeOccupancy;
layout(std430, binding = STRATA_BINDING_VOLUME_STATS) buffer VolumeStats {
    uint volumeStats[STRATA_VOLUME_STAT_WORDS];
};

// The camera the fragments were captured with (FragmentList), beyond util/ray.glsl's eye and
// view direction: the world offsets of the image's right and top edges (NDC x = 1, y = 1) at
// unit distance along the view direction (perspective) or on the eye plane (orthographic),
// and the clip planes' distances along the view direction.
uniform vec3 imageRightWorld;
uniform vec3 imageUpWorld;
uniform vec2 clipDistances;

const float kInfinity = uintBitsToFloat(0x7F800000u);

struct ViewRay {
    vec3 origin;
    vec3 dir;     // unit length, so t is the fragments' ray depth
    float tNear;  // where the near plane cuts the ray, as the rasterizer clips the meshes
    float tFar;
};

// [t0, t1] of the ray o + t d inside the index box [lo, hi]; t0 >= t1 when it misses. Axes
// the ray runs parallel to are tested explicitly rather than through 0 * inf.
vec2 boxSpan(vec3 lo, vec3 hi, vec3 o, vec3 d) {
    float t0 = -kInfinity;
    float t1 = kInfinity;
    for (int a = 0; a < 3; ++a) {
        if (abs(d[a]) < 1e-30) {
            if (o[a] < lo[a] || o[a] > hi[a]) return vec2(1.0, 0.0);
        } else {
            float ta = (lo[a] - o[a]) / d[a];
            float tb = (hi[a] - o[a]) / d[a];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    return vec2(t0, t1);
}

// [t0, t1) of the ray o + t d inside the clip box (world), half-open as insideClipBox: a ray
// that runs inside a face's plane belongs to the box on the face's upper side only, so two boxes
// sharing the face never both cast it. t0 >= t1 when it misses.
vec2 clipBoxSpan(vec3 o, vec3 d) {
    float t0 = -kInfinity;
    float t1 = kInfinity;
    for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
            if (o[a] < clipMinWorld[a] || o[a] >= clipMaxWorld[a]) return vec2(1.0, 0.0);
        } else {
            float ta = (clipMinWorld[a] - o[a]) / d[a];
            float tb = (clipMaxWorld[a] - o[a]) / d[a];
            t0 = max(t0, min(ta, tb));
            t1 = min(t1, max(ta, tb));
        }
    }
    return vec2(t0, t1);
}

ViewRay pixelRay(ivec2 pixel, ivec2 size) {
    // The pixel centre, as rasterization samples it.
    vec2 ndc = (vec2(pixel) + 0.5) / vec2(size) * 2.0 - 1.0;
    ViewRay ray;
    if (orthographic) {
        ray.origin = eyeWorld + ndc.x * imageRightWorld + ndc.y * imageUpWorld;
        ray.dir = viewDirWorld;
        ray.tNear = clipDistances.x;
        ray.tFar = clipDistances.y;
    } else {
        ray.origin = eyeWorld;
        ray.dir = normalize(viewDirWorld + ndc.x * imageRightWorld + ndc.y * imageUpWorld);
        float cosine = dot(ray.dir, viewDirWorld);
        ray.tNear = clipDistances.x / cosine;
        ray.tFar = clipDistances.y / cosine;
    }
    // The clip box cuts the ray's interval (a brick of a data-parallel render casts only its
    // part). The step grid stays the one measured from the eye (merge.glsl), so the steps
    // inside the box are those of the unclipped ray, and only the step that a face cuts differs.
    if (clipEnabled) {
        vec2 span = clipBoxSpan(ray.origin, ray.dir);
        ray.tNear = max(ray.tNear, span.x);
        ray.tFar = min(ray.tFar, span.y);
    }
    return ray;
}

vec2 boxSpan(int i, vec3 o, vec3 d) {
    return boxSpan(volumeParams[i].boxMin.xyz, volumeParams[i].boxMax.xyz, o, d);
}

// Sampler arrays may only be indexed with dynamically uniform values; constant indices are
// the portable way.
vec2 fetchVolume(int i, vec3 tc) {
#if STRATA_VOLUMES > 1
    if (i == 1) return texture(volumeTextures[1], tc).rg;
#endif
#if STRATA_VOLUMES > 2
    if (i == 2) return texture(volumeTextures[2], tc).rg;
#endif
#if STRATA_VOLUMES > 3
    if (i == 3) return texture(volumeTextures[3], tc).rg;
#endif
#if STRATA_VOLUMES > 4
    if (i == 4) return texture(volumeTextures[4], tc).rg;
#endif
#if STRATA_VOLUMES > 5
    if (i == 5) return texture(volumeTextures[5], tc).rg;
#endif
#if STRATA_VOLUMES > 6
    if (i == 6) return texture(volumeTextures[6], tc).rg;
#endif
#if STRATA_VOLUMES > 7
    if (i == 7) return texture(volumeTextures[7], tc).rg;
#endif
    return texture(volumeTextures[0], tc).rg;
}

// The interpolated value; with NaN voxels (stored as 0 with g = 0) the mean of the finite
// neighbours, and `finite` their interpolation weight (0: all neighbours were NaN).
float volumeValue(int i, vec3 tc, out float finite) {
    vec2 s = fetchVolume(i, tc);
    if (volumeParams[i].flags.y == 0u) {
        finite = 1.0;
        return s.r;
    }
    finite = s.g;
    return s.g > 0.0 ? s.r / s.g : 0.0;
}

bool sampledHere(int i, vec3 index) {
    return volumeParams[i].flags.z == 0u ||
           (all(greaterThanEqual(index, volumeParams[i].ownMin.xyz)) &&
            all(lessThan(index, volumeParams[i].ownMax.xyz)));
}

vec3 textureCoordinate(int i, vec3 index) { return (index + 0.5) * volumeParams[i].invDims.xyz; }

// Straight RGB and opacity per reference length at an index point. NaN voxels count as
// empty: their share of the interpolation thins the opacity.
vec4 classify(int i, vec3 index) {
    float finite;
    float v = volumeValue(i, textureCoordinate(i, index), finite);
    if (finite <= 0.0) return vec4(0.0);
    VolumeParams p = volumeParams[i];
    float u = clamp((v - p.lookup.x) * p.lookup.y, 0.0, 1.0);
    float texel = (u * float(STRATA_TF_WIDTH - 1) + 0.5) / float(STRATA_TF_WIDTH);
    vec4 c = texture(transferFunctions, vec2(texel, p.invDims.w));
    c.a *= finite;
    return c;
}

// Blinn-Phong headlight on the central-difference gradient (glsl/mesh/shading.glsl, the same
// constants as the meshes). Where the gradient vanishes there is no surface to orient, and the
// sample is lit as if it faced the eye.
vec3 shadeSample(int i, vec3 index, vec3 baseColor, vec3 posWorld) {
    vec3 tc = textureCoordinate(i, index);
    vec3 h = volumeParams[i].invDims.xyz;
    float f;
    vec3 g = vec3(volumeValue(i, tc + vec3(h.x, 0.0, 0.0), f) - volumeValue(i, tc - vec3(h.x, 0.0, 0.0), f),
                  volumeValue(i, tc + vec3(0.0, h.y, 0.0), f) - volumeValue(i, tc - vec3(0.0, h.y, 0.0), f),
                  volumeValue(i, tc + vec3(0.0, 0.0, h.z), f) - volumeValue(i, tc - vec3(0.0, 0.0, h.z), f));
    // An index-space gradient becomes a world-space one through the transposed inverse of
    // index -> world, i.e. the transposed linear part of world -> index.
    vec3 gradientWorld = transpose(mat3(volumeParams[i].worldToIndex)) * (0.5 * g);
    vec3 toEyeWorld = toEye(posWorld);
    if (dot(gradientWorld, gradientWorld) == 0.0) gradientWorld = toEyeWorld;
    return shadeHeadlight(baseColor, gradientWorld, toEyeWorld);
}

// Empty-space skipping: bricks of STRATA_BRICK_SIZE^3 cells whose values all map to opacity 0
// (C++ decides per frame from the brick's value range and the transfer function).
ivec3 brickOf(int i, vec3 index) {
    ivec3 n = ivec3(volumeParams[i].bricks.xyz);
    return clamp(ivec3(floor(index / float(STRATA_BRICK_SIZE))), ivec3(0), n - 1);
}

bool brickOccupied(int i, ivec3 brick) {
    uvec4 b = volumeParams[i].bricks;
    uint texel = b.w + (uint(brick.z) * b.y + uint(brick.y)) * b.x + uint(brick.x);
    ivec2 at = ivec2(texel % uint(STRATA_OCCUPANCY_WIDTH), texel / uint(STRATA_OCCUPANCY_WIDTH));
    return texelFetch(volumeOccupancy, at, 0).r != 0u;
}

// Where the ray o + t d leaves the brick; the first and last bricks of an axis reach to
// infinity there, since the volume's box ends the march anyway.
float brickExit(int i, ivec3 brick, vec3 o, vec3 d) {
    ivec3 n = ivec3(volumeParams[i].bricks.xyz);
    float t = kInfinity;
    for (int a = 0; a < 3; ++a) {
        if (d[a] > 0.0 && brick[a] < n[a] - 1) {
            t = min(t, (float((brick[a] + 1) * STRATA_BRICK_SIZE) - o[a]) / d[a]);
        } else if (d[a] < 0.0 && brick[a] > 0) {
            t = min(t, (float(brick[a] * STRATA_BRICK_SIZE) - o[a]) / d[a]);
        }
    }
    return t;
}

// Per-pixel jitter in [0, 1) for the step grid (PCG hash of the pixel and the seed).
uniform uint jitterSeed;
uniform bool jitterEnabled;

float pixelJitter(ivec2 pixel) {
    if (!jitterEnabled) return 0.0;
    uint v = uint(pixel.x) * 1973u + uint(pixel.y) * 9277u + jitterSeed * 26699u;
    v = v * 747796405u + 2891336453u;
    uint w = ((v >> ((v >> 28u) + 4u)) ^ v) * 277803737u;
    w = (w >> 22u) ^ w;
    return float(w >> 8u) / 16777216.0;
}
