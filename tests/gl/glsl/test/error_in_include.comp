#version 450 core
// The compile error is in test/broken.glsl, line 6.
#include "test/a.glsl"
#include "test/broken.glsl"
layout(local_size_x = 1) in;
void main() {}
