#version 450 core
// VolumeSlice (examples/plugin): one invocation per pixel of an axis-aligned slice. The float32
// counterpart of VolumeSlice::sliceOnCpu (volume_slice.cpp), which documents the mapping:
// pixel (x, y) lies at index coordinates u = x / scale, v = (height - 1 - y) / scale in the
// slice plane and w = position * (n_w - 1) across it; the scalar is interpolated trilinearly
// with texelFetch (no filtering hardware, so the arithmetic is the reference's) and coloured by
// the transfer function, premultiplied. A pixel whose interpolation uses a non-finite voxel is
// transparent.

#include "volume_slice/bindings.h"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = VOLUME_SLICE_TEXTURE_SCALARS) uniform sampler3D scalars;

// A transfer-function point (std430, 32 bytes): its colour, then its value in .x.
struct Point {
    vec4 color;
    vec4 value;
};
layout(std430, binding = VOLUME_SLICE_BINDING_POINTS) readonly buffer Points { Point points[]; };
layout(std430, binding = VOLUME_SLICE_BINDING_PIXELS) writeonly buffer Pixels { vec4 pixels[]; };

uniform ivec2 size;      // the image, pixels
uniform ivec3 axes;      // which index axis (0: i, 1: j, 2: k) is u, v and w
uniform ivec3 dimensions;
uniform int scale;       // pixels per voxel step in the plane
uniform float across;    // w, the continuous index across the slice
uniform int pointCount;

// TransferFunction::sample: the end colours beyond the end points, linear between points.
vec4 transfer(float value) {
    if (value <= points[0].value.x)
        return points[0].color;
    if (value >= points[pointCount - 1].value.x)
        return points[pointCount - 1].color;
    for (int i = 1; i < pointCount; ++i) {
        if (value <= points[i].value.x) {
            const float span = points[i].value.x - points[i - 1].value.x;
            const float t = span > 0.0 ? (value - points[i - 1].value.x) / span : 1.0;
            return mix(points[i - 1].color, points[i].color, t);
        }
    }
    return points[pointCount - 1].color;
}

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, size)))
        return;
    // The continuous index of the pixel's sample, then its cell's lower corner and the weights
    // along each axis. The last sample of an axis is the far corner of the last cell (weight 1);
    // an axis of one sample has only the corner 0 (the coordinate is 0 there).
    vec3 coordinate;
    coordinate[axes.x] = float(pixel.x) / float(scale);
    coordinate[axes.y] = float(size.y - 1 - pixel.y) / float(scale);
    coordinate[axes.z] = across;
    const ivec3 last = dimensions - 1;
    const ivec3 lower = clamp(ivec3(floor(coordinate)), ivec3(0), max(last - 1, ivec3(0)));
    const vec3 f = coordinate - vec3(lower);
    float value = 0.0;
    bool finite = true;
    for (int corner = 0; corner < 8; ++corner) {
        const ivec3 offset = ivec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        const vec3 w = mix(1.0 - f, f, vec3(offset));
        const float weight = w.x * w.y * w.z;
        if (weight == 0.0)
            continue;
        const float v = texelFetch(scalars, min(lower + offset, last), 0).r;
        finite = finite && !isnan(v) && !isinf(v);
        value += weight * v;
    }
    const vec4 color = finite ? transfer(value) : vec4(0.0);
    pixels[pixel.y * size.x + pixel.x] = vec4(color.rgb * color.a, color.a);
}
