#version 450 core
// plugin_test's TestFill: one invocation per pixel of a size.x by size.y image, rows from the
// top. Found through the module's own shader folder (next to plugin_test.so).
//
// Defines: PLUGIN_TEST_BINDING_PIXELS, the storage binding C++ chose for the pixels.

layout(local_size_x = 8, local_size_y = 8) in;

layout(std430, binding = PLUGIN_TEST_BINDING_PIXELS) writeonly buffer Pixels { vec4 pixels[]; };

uniform ivec2 size;
uniform float level;

void main() {
    const ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(pixel, size)))
        return;
    pixels[pixel.y * size.x + pixel.x] =
        vec4(level * float(pixel.x + 1) / float(size.x), level * float(pixel.y + 1) / float(size.y),
             level, 1.0);
}
