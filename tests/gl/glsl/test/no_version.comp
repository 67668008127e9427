// No #version line before the code: an error, since GLSL would fall back to 1.10.

layout(local_size_x = 1) in;
void main() {}
