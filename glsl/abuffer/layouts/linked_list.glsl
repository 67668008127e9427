// The linked list (modules/render/layouts/linked_list.cpp): a head per pixel and 12-byte nodes
// from one global counter. Included by abuffer/storage.glsl.
struct Node {
    uint color;
    uint depth;
    uint next;
};
layout(std430, binding = STRATA_BINDING_ABUFFER_HEADS) coherent buffer Heads { uint heads[]; };
layout(std430, binding = STRATA_BINDING_ABUFFER_FRAGMENTS) buffer Nodes { Node nodes[]; };

void storeFragment(ivec2 pixel, uvec2 f) {
    uint index = atomicAdd(counters[STRATA_COUNTER_FRAGMENTS], 1u);
    if (index >= abufferCapacity) {
        // The counter keeps counting, so the collector learns how much it needs.
        atomicAdd(counters[STRATA_COUNTER_DROPPED], 1u);
        return;
    }
    uint previous = atomicExchange(heads[pixelIndex(pixel)], index);
    nodes[index] = Node(f.x, f.y, previous);
}

#ifdef STRATA_GATHER
void gatherPixel(ivec2 pixel) {
    for (uint node = heads[pixelIndex(pixel)]; node != STRATA_ABUFFER_END; node = nodes[node].next) {
        gather(uvec2(nodes[node].color, nodes[node].depth));
    }
}
#endif
