// Blinn-Phong headlight constants, shared by C++ (tests compute the exact expected colour) and
// GLSL (glsl/mesh/shading.glsl). Plain #defines, valid in both languages.
#ifndef STRATA_SHADING_CONSTANTS_H
#define STRATA_SHADING_CONSTANTS_H

#define STRATA_SHADING_AMBIENT 0.15
#define STRATA_SHADING_DIFFUSE 0.75
#define STRATA_SHADING_SPECULAR 0.25
#define STRATA_SHADING_SHININESS 32.0

#endif
