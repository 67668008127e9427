// Included twice by include_once.comp and once more through b.glsl: a second copy would
// redefine valueA() and fail to compile.
uint valueA() { return 7u; }
