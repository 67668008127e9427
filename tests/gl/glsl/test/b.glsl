#pragma once
#include "test/a.glsl"

uint valueB() { return valueA() + 1u; }
