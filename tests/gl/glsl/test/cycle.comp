#version 450 core
#include "test/cycle_a.glsl"
layout(local_size_x = 1) in;

layout(std430, binding = 0) buffer Output {
    uint values[];
};

void main() { values[0] = cycleA() + cycleB(); }
