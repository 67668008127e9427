// Includes a.glsl, then fails on line 4: the line count must resume after the include.
#include "test/a.glsl"

uint outer() { return valueA() + undeclaredInOuter; }
