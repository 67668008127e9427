#version 450 core
// A-buffer capture: shades each transparent fragment and stores it in the layout's storage.
// Early depth testing against the opaque pre-pass (depth writes off) means fragments hidden
// behind opaque geometry never reach the shader and are never stored.

layout(early_fragment_tests) in;

#include "mesh/shading.glsl"
#include "util/ray.glsl"
#include "abuffer/storage.glsl"

in vec3 posWorld;
in vec3 normalWorld;
in vec4 baseColor;

void main() {
    float alpha = baseColor.a;
    // Fully transparent fragments contribute nothing; storing them would only cost memory.
    if (alpha <= 0.0) return;
    vec3 color = shadeHeadlight(baseColor.rgb, normalWorld, toEye(posWorld));
    storeFragment(ivec2(gl_FragCoord.xy), packFragment(color, alpha, rayDepth(posWorld)));
}
