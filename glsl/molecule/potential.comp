#version 450 core
// The electrostatic potential of the atoms' charges on a regular grid, one invocation per
// voxel: the float32 counterpart of strata::potentialOnGrid (algorithm/electrostatics.h), which
// documents the formula, the clamping at atom radii and the cutoff switch.
//
// With a cutoff the atoms come sorted into cubic cells (half the cutoff wide), and a voxel visits
// only the cells within `cellReach` of its own whose box comes closer than the cutoff (a
// margin of 1e-3 cells keeps float rounding at cell faces from losing an atom); without one it
// visits every atom.
//
// Defines: STRATA_POTENTIAL_CUTOFF (0/1), STRATA_POTENTIAL_SCREENED (0/1: Debye-Hückel).

#include "util/bindings.h"

layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;

// 32 bytes per atom (std430):
//   +0   vec4 positionCharge  x, y, z (Å, relative to the grid origin), charge (e)
//   +16  vec4 radius          clamp radius (Å), 0, 0, 0
struct PotentialAtom {
    vec4 positionCharge;
    vec4 radius;
};

layout(std430, binding = STRATA_BINDING_POTENTIAL_ATOMS) readonly buffer Atoms {
    PotentialAtom atoms[];
};
// Per cell (x fastest): the first atom of the cell in `atoms` and how many follow.
layout(std430, binding = STRATA_BINDING_POTENTIAL_CELLS) readonly buffer Cells { uvec2 cells[]; };
layout(std430, binding = STRATA_BINDING_POTENTIAL_VALUES) writeonly buffer Values { float values[]; };

uniform ivec3 dimensions;
uniform float spacing;
uniform float coulombFactor;       // K / eps in the output unit
uniform float inverseDebyeLength;  // 1 / Å
uniform uint atomCount;
uniform float cutoff;       // Å
uniform float switchStart;  // Å, where the switch begins (0.9 * cutoff)
uniform ivec3 cellDimensions;
uniform vec3 cellOrigin;  // Å, relative to the grid origin
uniform float cellSize;   // Å
uniform int cellReach;    // cells to visit on each side: ceil(cutoff / cellSize)

float term(uint index, vec3 posGrid) {
    vec4 pc = atoms[index].positionCharge;
    float distance = length(pc.xyz - posGrid);
    float s = 1.0;
#if STRATA_POTENTIAL_CUTOFF
    if (distance >= cutoff) return 0.0;
    if (distance > switchStart) {
        float x = (distance - switchStart) / (cutoff - switchStart);
        s = 1.0 - x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
    }
#endif
    float r = max(distance, atoms[index].radius.x);
    float phi = pc.w / r;
#if STRATA_POTENTIAL_SCREENED
    phi *= exp(-r * inverseDebyeLength);
#endif
    return phi * s;
}

void main() {
    ivec3 voxel = ivec3(gl_GlobalInvocationID);
    if (voxel.x >= dimensions.x || voxel.y >= dimensions.y || voxel.z >= dimensions.z) return;
    vec3 posGrid = vec3(voxel) * spacing;
    float sum = 0.0;
#if STRATA_POTENTIAL_CUTOFF
    ivec3 cell = ivec3(floor((posGrid - cellOrigin) / cellSize));
    ivec3 lo = max(cell - ivec3(cellReach), ivec3(0));
    ivec3 hi = min(cell + ivec3(cellReach), cellDimensions - ivec3(1));
    float reach = cutoff + 1e-3 * cellSize;
    for (int z = lo.z; z <= hi.z; ++z) {
        for (int y = lo.y; y <= hi.y; ++y) {
            for (int x = lo.x; x <= hi.x; ++x) {
                vec3 boxMin = cellOrigin + vec3(x, y, z) * cellSize;
                vec3 outside = max(max(boxMin - posGrid, posGrid - (boxMin + vec3(cellSize))), vec3(0.0));
                if (dot(outside, outside) >= reach * reach) continue;
                uvec2 range = cells[x + cellDimensions.x * (y + cellDimensions.y * z)];
                uint end = range.x + range.y;
                for (uint i = range.x; i < end; ++i) {
                    sum += term(i, posGrid);
                }
            }
        }
    }
#else
    for (uint i = 0u; i < atomCount; ++i) {
        sum += term(i, posGrid);
    }
#endif
    values[voxel.x + dimensions.x * (voxel.y + dimensions.y * voxel.z)] = sum * coulombFactor;
}
