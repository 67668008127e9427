#version 450 core
#include "test/has_version.glsl"
layout(local_size_x = 1) in;
void main() {}
