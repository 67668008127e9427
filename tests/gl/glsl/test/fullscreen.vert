#version 450 core
// One triangle covering the viewport, without vertex attributes.
void main() {
    vec2 posNdc = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1) - 1.0);
    gl_Position = vec4(posNdc, 0.0, 1.0);
}
