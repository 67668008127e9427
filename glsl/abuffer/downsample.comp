#version 450 core
// Downsample of a supersampled resolve: each output pixel from its samplesPerAxis^2
// sub-samples (a square of them, pixel p covering sub-samples p * samplesPerAxis + [0, n)^2),
// written at p + outOrigin (a tile's pixels into the whole image).
//   colour:     the mean of the premultiplied colours (a box filter: the area average of what
//               the sub-sample rays saw, so a pixel inside a surface keeps its colour and an
//               edge pixel gets its coverage; premultiplied, so a transparent layer's share is
//               weighted by its opacity as compositing requires)
//   depth:      the nearest sub-sample's (+infinity only where no sub-sample met anything), so
//               the depth channel is always the depth of a surface some ray met
//   complexity: the largest sub-sample's fragment count (what the costliest sort of the pixel
//               saw; an integer, so the complexity map's scale keeps its meaning)

#include "util/bindings.h"

layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = STRATA_IMAGE_SAMPLES_COLOR, rgba32f) uniform readonly image2D samplesColor;
layout(binding = STRATA_IMAGE_SAMPLES_DEPTH, r32f) uniform readonly image2D samplesDepth;
layout(binding = STRATA_IMAGE_SAMPLES_COMPLEXITY, r32ui) uniform readonly uimage2D
    samplesComplexity;
layout(binding = STRATA_IMAGE_OUT_COLOR, rgba32f) uniform writeonly image2D outColor;
layout(binding = STRATA_IMAGE_OUT_DEPTH, r32f) uniform writeonly image2D outDepth;
layout(binding = STRATA_IMAGE_OUT_COMPLEXITY, r32ui) uniform writeonly uimage2D outComplexity;

uniform int samplesPerAxis;
uniform ivec2 outSize;    // of the pixels this pass makes: the image's, or a tile's
uniform ivec2 outOrigin;  // where they lie in the output (a tile's origin in image pixels)

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, outSize))) return;
    vec4 colorSum = vec4(0.0);
    float nearest = uintBitsToFloat(0x7F800000u);  // +infinity
    uint most = 0u;
    for (int j = 0; j < samplesPerAxis; ++j) {
        for (int i = 0; i < samplesPerAxis; ++i) {
            const ivec2 sub = pixel * samplesPerAxis + ivec2(i, j);
            colorSum += imageLoad(samplesColor, sub);
            nearest = min(nearest, imageLoad(samplesDepth, sub).r);
            most = max(most, imageLoad(samplesComplexity, sub).r);
        }
    }
    const ivec2 at = pixel + outOrigin;
    imageStore(outColor, at, colorSum / float(samplesPerAxis * samplesPerAxis));
    imageStore(outDepth, at, vec4(nearest));
    imageStore(outComplexity, at, uvec4(most));
}
