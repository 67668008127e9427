// Volume ray casting merged with the sorted fragments: the merge step of merge sort (the
// paper's section 4), front to back in one loop, over several volumes at once. Included by
// glsl/abuffer/resolve.comp, which declares the sorted kept[] fragments, keptCount,
// terminationOpacity and depthOpacity.
//
// Variants (defines from C++): STRATA_VOLUMES, STRATA_STEP_SPLITTING (a fragment inside a ray
// step splits it; 0 only to measure what that buys), STRATA_EMPTY_SPACE_SKIPPING.
//
// The ray is cut into steps at the lines of a grid of spacing dt (the finest step among the
// volumes the ray is in), measured from the eye and shifted per pixel by the jitter, and at
// every event: a volume's entry or exit (analytic ray-box intersection in its index frame,
// clipped to the near plane, the far plane and the opaque surface) and every fragment. A step
// samples each volume it is in at its midpoint; their optical depths add and their colours mix
// in proportion (emission-absorption), so overlapping volumes are integrated together, in any
// input order alike. For piecewise-constant material the result is exact whatever dt is.
//
//   t:  entry        fragment              exit
//        |  step  |  st|ep  |  step  |  step |
//        ^grid    ^grid^    ^grid    ^grid   ^
//                      split

#include "raycast/volumes.glsl"

float volumeEnter[STRATA_VOLUMES];  // +infinity: the ray misses the volume
float volumeExit[STRATA_VOLUMES];
vec3 indexOrigin[STRATA_VOLUMES];   // the ray in the volume's index frame: o + t d
vec3 indexDir[STRATA_VOLUMES];
float occupiedUntil[STRATA_VOLUMES];  // the ray is in a non-empty brick until there

// Grid lines are (k + jitter) * dt for whole k, computed the same way wherever they are
// reached, so that skipping empty space lands on the very lines stepping would.
float nextGridLine(float t, float dt, float jitter) {
    float k = floor(t / dt - jitter) + 1.0;
    float g = (k + jitter) * dt;
    // A line closer than 1e-4 dt would only cost a sample.
    if (g <= t + 1e-4 * dt) g = (k + 1.0 + jitter) * dt;
    return g;
}

float lastGridLine(float t, float dt, float jitter) {
    float k = floor(t / dt - jitter);
    float g = (k + jitter) * dt;
    if (g > t) g = (k - 1.0 + jitter) * dt;
    return g;
}

bool volumeActive(int i, float t) { return volumeEnter[i] <= t && t < volumeExit[i]; }

void compositeWithVolumes(ivec2 pixel, float opaqueT, inout vec4 sum, inout float depth,
                          inout bool depthFound) {
    ViewRay ray = pixelRay(pixel, abufferSize);
    float tEnd = min(opaqueT, ray.tFar);
    float tStart = kInfinity;
    float tLast = -kInfinity;
    for (int i = 0; i < STRATA_VOLUMES; ++i) {
        mat4 m = volumeParams[i].worldToIndex;
        indexOrigin[i] = (m * vec4(ray.origin, 1.0)).xyz;
        indexDir[i] = mat3(m) * ray.dir;
        vec2 span = boxSpan(i, indexOrigin[i], indexDir[i]);
        span.x = max(span.x, ray.tNear);
        span.y = min(span.y, tEnd);
        if (span.x < span.y) {
            tStart = min(tStart, span.x);
            tLast = max(tLast, span.y);
        } else {
            span = vec2(kInfinity);
        }
        volumeEnter[i] = span.x;
        volumeExit[i] = span.y;
        occupiedUntil[i] = -kInfinity;
    }

    float jitter = pixelJitter(pixel);
    float t = tStart;  // everything in front of t is composited
    uint next = 0u;    // the next fragment
    uint samples = 0u;
    uint skipped = 0u;
    // The guard only bounds a broken input (a step that cannot advance); real rays end long
    // before it.
    for (int guard = 0; guard < (1 << 22) && sum.a < terminationOpacity; ++guard) {
        float tFragment = next < keptCount ? fragmentDepth(kept[next]) : kInfinity;
        // An appended capture's opaque surfaces may hide fragments stored before them.
        if (tFragment >= opaqueT) tFragment = kInfinity;
        if (t >= tLast) t = kInfinity;
        if (tFragment <= t) {
            if (tFragment == kInfinity) break;
            vec4 c = fragmentColor(kept[next]);
            float w = (1.0 - sum.a) * c.a;
            sum += vec4(w * c.rgb, w);
            if (!depthFound && sum.a >= depthOpacity) {
                depth = tFragment;
                depthFound = true;
            }
            ++next;
            continue;
        }

        // The volumes the step from t is in, the finest step among them, the next boundary.
        float dt = kInfinity;
        float tBoundary = kInfinity;
        for (int i = 0; i < STRATA_VOLUMES; ++i) {
            if (volumeActive(i, t)) {
                dt = min(dt, volumeParams[i].boxMin.w);
                tBoundary = min(tBoundary, volumeExit[i]);
            } else if (volumeEnter[i] > t) {
                tBoundary = min(tBoundary, volumeEnter[i]);
            }
        }
        if (dt == kInfinity) {
            // Between volumes: on to the next entry (a fragment before it goes first).
            t = tBoundary;
            continue;
        }

#if STRATA_EMPTY_SPACE_SKIPPING
        // Whole grid steps inside bricks that are empty in every volume here contribute
        // nothing: skip them. Landing on a grid line keeps the steps after the skip exactly the
        // ones stepping would have taken, so the image does not change.
        bool empty = true;
        float tSkip = kInfinity;
        for (int i = 0; i < STRATA_VOLUMES && empty; ++i) {
            if (!volumeActive(i, t)) continue;
            // Still in the non-empty brick found before: no need to look again. (An exit
            // computed a little late only means a step less skipped.)
            if (t < occupiedUntil[i]) {
                empty = false;
                continue;
            }
            ivec3 brick = brickOf(i, indexOrigin[i] + t * indexDir[i]);
            float exit = brickExit(i, brick, indexOrigin[i], indexDir[i]);
            if (brickOccupied(i, brick)) {
                occupiedUntil[i] = exit;
                empty = false;
            } else {
                tSkip = min(tSkip, exit);
            }
        }
        if (empty) {
            float g = lastGridLine(min(min(tSkip, tBoundary), tFragment), dt, jitter);
            if (g > t) {
                skipped += uint(max((g - t) / dt, 1.0));
                t = g;
                continue;
            }
        }
#endif

        float t1 = min(nextGridLine(t, dt, jitter), tBoundary);
#if STRATA_STEP_SPLITTING
        t1 = min(t1, tFragment);
#endif
        float len = t1 - t;
        float tMid = t + 0.5 * len;
        vec3 posWorld = ray.origin + tMid * ray.dir;
        float tau = 0.0;
        vec3 emission = vec3(0.0);
        for (int i = 0; i < STRATA_VOLUMES; ++i) {
            if (!volumeActive(i, t)) continue;
            vec3 index = indexOrigin[i] + tMid * indexDir[i];
            vec4 c = classify(i, index);
            // boxMax.w = opacityScale / reference length: the step in reference lengths.
            float ti = opticalDepth(c.a, len * volumeParams[i].boxMax.w);
            if (ti > 0.0) {
                vec3 rgb = volumeParams[i].flags.x != 0u ? shadeSample(i, index, c.rgb, posWorld)
                                                         : c.rgb;
                tau += ti;
                emission += ti * rgb;
            }
        }
        ++samples;
        if (tau > 0.0) {
            float a = alphaFromOpticalDepth(tau);
            float w = (1.0 - sum.a) * a;
            if (!depthFound && sum.a + w >= depthOpacity) {
                // Where in the step the opacity reaches depthOpacity, the step taken as
                // homogeneous: 1 - (1 - A) exp(-tau x / len) = depthOpacity.
                float x = len * log((1.0 - sum.a) / max(1.0 - depthOpacity, 1e-30)) / tau;
                depth = t + clamp(x, 0.0, len);
                depthFound = true;
            }
            sum += vec4(w * (emission / tau), w);
        }
        t = t1;
    }
    if (samples > 0u) atomicAdd(volumeStats[STRATA_VOLUME_STAT_SAMPLES], samples);
    if (skipped > 0u) atomicAdd(volumeStats[STRATA_VOLUME_STAT_SKIPPED], skipped);
    if (tStart < kInfinity) atomicAdd(volumeStats[STRATA_VOLUME_STAT_RAYS], 1u);
}
