// Blinn-Phong with a headlight: the light sits at the eye, so L = V and H = V. Two-sided: a
// back face is lit like the front face seen from the eye.
#include "mesh/shading_constants.h"

vec3 shadeHeadlight(vec3 baseColor, vec3 normalWorld, vec3 toEyeWorld) {
    vec3 n = normalize(normalWorld);
    vec3 v = normalize(toEyeWorld);
    float nDotV = dot(n, v);
    if (nDotV < 0.0) {
        n = -n;
        nDotV = -nDotV;
    }
    float diffuse = STRATA_SHADING_DIFFUSE * nDotV;
    float specular = STRATA_SHADING_SPECULAR * pow(nDotV, STRATA_SHADING_SHININESS);
    return baseColor * (STRATA_SHADING_AMBIENT + diffuse) + vec3(specular);
}
