#version 450 core
// util/bindings.h lives in the project's glsl/ folder, which is on the search path by default.
#include "util/bindings.h"
layout(local_size_x = 1) in;
void main() {}
