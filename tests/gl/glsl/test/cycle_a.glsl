// cycle_a.glsl and cycle_b.glsl include each other; include-once ends the cycle.
#include "test/cycle_b.glsl"
uint cycleA() { return 1u; }
