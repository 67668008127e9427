#version 450 core
#include "test/a.glsl"
#include "test/a.glsl"
#include "test/b.glsl"
layout(local_size_x = 1) in;

layout(std430, binding = 0) buffer Output {
    uint values[];
};

void main() {
    values[0] = valueA();
    values[1] = valueB();
}
