#version 450 core
// Includes the file that STRATA_PICK (a define from C++) names.
#include STRATA_PICK
layout(local_size_x = 1) in;

layout(std430, binding = 0) buffer Output {
    uint values[];
};

void main() { values[0] = valueA(); }
