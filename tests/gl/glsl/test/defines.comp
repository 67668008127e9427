#version 450 core
// STRATA_TEST_VALUE and (optionally) STRATA_TEST_FLAG come from C++.
layout(local_size_x = 1) in;

layout(std430, binding = 0) buffer Output {
    uint values[];
};

void main() {
    values[0] = STRATA_TEST_VALUE;
#ifdef STRATA_TEST_FLAG
    values[1] = 1u;
#else
    values[1] = 2u;
#endif
}
