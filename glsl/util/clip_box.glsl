// The clip box of a capture (FragmentList::clipBox, the collector's clipBox property): only
// what lies inside it is rendered. Half-open, min <= p < max on every axis, so that a point on
// a face two boxes share (the bricks of `strata run --distribute data`) belongs to exactly one.
// clipEnabled false: no clipping (clipMinWorld and clipMaxWorld are then not read).
uniform bool clipEnabled;
uniform vec3 clipMinWorld;
uniform vec3 clipMaxWorld;

bool insideClipBox(vec3 posWorld) {
    return !clipEnabled ||
           (all(greaterThanEqual(posWorld, clipMinWorld)) && all(lessThan(posWorld, clipMaxWorld)));
}
