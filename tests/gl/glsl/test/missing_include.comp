#version 450 core
// Line 3 includes a file that does not exist.
#include "util/nope.glsl"
layout(local_size_x = 1) in;
void main() {}
