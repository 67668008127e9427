// VolumeSlice's binding points, shared by C++ (#include "glsl/volume_slice/bindings.h") and
// GLSL (#include "volume_slice/bindings.h", found through the module's shader folder). Like
// Strata's glsl/util/bindings.h it holds only '//' comments, the guard and '#define NAME
// <integer>' lines, which both preprocessors accept. A compute pass of its own binds what it
// needs, so these numbers need not avoid Strata's.
#ifndef VOLUME_SLICE_BINDINGS_H
#define VOLUME_SLICE_BINDINGS_H

#define VOLUME_SLICE_TEXTURE_SCALARS 0  // sampler3D, r32f: the sampled scalar per voxel
#define VOLUME_SLICE_BINDING_POINTS 0   // storage: the transfer function's points
#define VOLUME_SLICE_BINDING_PIXELS 1   // storage: vec4 per pixel, rows from the top

#endif
