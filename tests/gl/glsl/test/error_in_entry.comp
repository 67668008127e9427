/* GLSL allows comments before #version; the line numbers must count them,
   and the includes and defines before the error must not shift it. */
#version 450 core
#include "test/a.glsl"
#include "test/b.glsl"
layout(local_size_x = 1) in;
void main() {
    uint x = valueB();
    x += undeclaredInEntry;
}
