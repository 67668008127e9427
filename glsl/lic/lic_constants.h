// Variant values of glsl/lic/lic.comp, shared by C++ (LicVolume sets them as defines) and GLSL.
// Plain #defines, valid in both languages.
#ifndef STRATA_LIC_CONSTANTS_H
#define STRATA_LIC_CONSTANTS_H

// STRATA_LIC_INTEGRATOR
#define STRATA_LIC_EULER 0
#define STRATA_LIC_RK4 1
// STRATA_LIC_KERNEL
#define STRATA_LIC_BOX 0
#define STRATA_LIC_HANN 1

#endif
