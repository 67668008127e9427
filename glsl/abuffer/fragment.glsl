// A stored fragment is two 32-bit words (8 bytes):
//
//   bit 31       24 23       16 15        8 7         0
//   +-----------+-----------+-----------+-----------+
//   |   alpha   |   blue    |   green   |    red    |  word 0: packUnorm4x8, straight alpha
//   +-----------+-----------+-----------+-----------+
//   |        ray depth t, IEEE-754 float32 bits     |  word 1
//   +-----------------------------------------------+
//
// Linked-list nodes add a third word, the next node (12 bytes); pages keep one fill count and
// one next-page word per page instead. Ray depths are positive, so their bit patterns order like
// the floats, and (depth, colour) as a pair of uints is the sort key: equal depths fall back to
// the colour bits, which makes coplanar fragments composite in an order that does not depend
// on draw order.
#include "abuffer/layouts.h"

uvec2 packFragment(vec3 color, float alpha, float depth) {
    return uvec2(packUnorm4x8(vec4(clamp(color, 0.0, 1.0), clamp(alpha, 0.0, 1.0))),
                 floatBitsToUint(depth));
}

vec4 fragmentColor(uvec2 f) { return unpackUnorm4x8(f.x); }
float fragmentDepth(uvec2 f) { return uintBitsToFloat(f.y); }

bool fragmentLess(uvec2 a, uvec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }
