#version 450 core
// Each invocation writes its gl_GlobalInvocationID at its linear index.
layout(local_size_x = 4, local_size_y = 2, local_size_z = 2) in;

layout(std430, binding = 0) buffer Output {
    uvec4 ids[];
};

void main() {
    uvec3 total = gl_NumWorkGroups * gl_WorkGroupSize;
    uvec3 id = gl_GlobalInvocationID;
    uint index = (id.z * total.y + id.y) * total.x + id.x;
    ids[index] = uvec4(id, 1u);
}
