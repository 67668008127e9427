#version 450 core
// Evaluates the resolve pass's opacity correction (glsl/raycast/opacity.glsl) for a table of
// (alpha, ratio) pairs, next to the naive 1 - pow(1 - alpha, ratio), so that the test can
// compare both with a double-precision reference.
#include "raycast/opacity.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer Inputs { vec2 inputs[]; };    // alpha, ratio
layout(std430, binding = 1) writeonly buffer Outputs { vec2 outputs[]; };  // stable, naive

uniform uint count;

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= count) return;
    vec2 v = inputs[i];
    outputs[i] = vec2(correctOpacity(v.x, v.y), 1.0 - pow(1.0 - v.x, v.y));
}
