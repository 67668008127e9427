#version 450 core
// Shows a linear, premultiplied RGBA image on an 8-bit window: composites it over black and
// encodes sRGB. flipRows: the texture's row 0 is the image's top row (an Image uploaded from
// the CPU), so v is flipped; off for a texture in GL's own row order (the compositor's).
in vec2 uv;
layout(location = 0) out vec4 outColor;

layout(binding = 0) uniform sampler2D image;
uniform bool flipRows;

vec3 encodeSrgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}

void main() {
    vec4 c = texture(image, vec2(uv.x, flipRows ? 1.0 - uv.y : uv.y));
    outColor = vec4(encodeSrgb(c.rgb), 1.0);
}
