// No A-buffer: the resolve of a capture that stored no transparent fragments (every mesh
// opaque). Nothing is bound and nothing is gathered.
void storeFragment(ivec2 pixel, uvec2 f) {}

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {}
#endif
