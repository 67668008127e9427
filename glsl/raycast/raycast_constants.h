// Volume ray casting constants shared by C++ (modules/render/volume_raycaster.cpp) and GLSL
// (glsl/raycast/*.glsl). Plain #defines, valid in both languages.
#ifndef STRATA_RAYCAST_CONSTANTS_H
#define STRATA_RAYCAST_CONSTANTS_H

// Volumes one resolve pass integrates together (one texture unit each, plus one for the
// transfer functions: 9 of the 16 units every OpenGL 4.5 compute stage has).
#define STRATA_MAX_VOLUMES 8
// Samples per transfer-function row (RGBA32F, linear filtering).
#define STRATA_TF_WIDTH 1024
// Edge of an empty-space-skipping brick, in voxels.
#define STRATA_BRICK_SIZE 4
// The bricks' occupancy: one R8UI texel per brick (1: not empty), every volume's bricks one
// after the other, in rows of this many texels (a power of two). A texture, not a shader
// storage buffer: llvmpipe loads from a storage buffer lane by lane (a test in the ray loop
// cost more than a ray step), a texel fetch is one gather.
#define STRATA_OCCUPANCY_WIDTH 4096

// Words of the ray-casting statistics buffer (STRATA_BINDING_VOLUME_STATS).
#define STRATA_VOLUME_STAT_SAMPLES 0  // volume samples taken (ray steps integrated)
#define STRATA_VOLUME_STAT_SKIPPED 1  // steps skipped over empty bricks
#define STRATA_VOLUME_STAT_RAYS 2     // pixels whose ray met a volume
#define STRATA_VOLUME_STAT_WORDS 4

#endif
