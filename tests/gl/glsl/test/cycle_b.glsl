#include "test/cycle_a.glsl"
uint cycleB() { return 2u; }
