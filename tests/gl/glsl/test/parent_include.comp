#version 450 core
#include "../secret.glsl"
layout(local_size_x = 1) in;
void main() {}
