#version 450 core
// Opaque pre-pass: shaded colour and ray depth of the nearest opaque surface.

#include "mesh/shading.glsl"
#include "util/ray.glsl"

in vec3 posWorld;
in vec3 normalWorld;
in vec4 baseColor;

layout(location = 0) out vec4 outColor;
layout(location = 1) out float outRayDepth;

void main() {
    outColor = vec4(shadeHeadlight(baseColor.rgb, normalWorld, toEye(posWorld)), 1.0);
    outRayDepth = rayDepth(posWorld);
}
