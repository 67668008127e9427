#version 450 core

layout(location = 0) in vec3 posModel;
layout(location = 1) in vec3 normalModel;
layout(location = 2) in vec4 colorIn;

uniform mat4 worldToClip;
uniform vec4 materialColor;    // rgb and opacity
uniform bool useVertexColors;

out vec3 posWorld;
out vec3 normalWorld;
out vec4 baseColor;

void main() {
    // Meshes are stored in world coordinates.
    posWorld = posModel;
    normalWorld = normalModel;
    baseColor = useVertexColors ? vec4(colorIn.rgb, materialColor.a) : materialColor;
    gl_Position = worldToClip * vec4(posModel, 1.0);
}
