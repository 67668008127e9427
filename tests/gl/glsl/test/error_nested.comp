#version 450 core
// The compile error is in test/nested_outer.glsl, line 4.
#include "test/nested_outer.glsl"
layout(local_size_x = 1) in;
void main() {}
