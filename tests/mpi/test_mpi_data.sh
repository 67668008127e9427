#!/usr/bin/env bash
# strata run --distribute data under mpirun on this machine (issue 16): the composite of the
# ranks' bricks against the one-process image, and failing ranks.
# Usage: test_mpi_data.sh STRATA IMAGE_COMPARE SOURCE_DIR CASE
#   CASE: heart | pieces | shells | supersampled | inside | edgeon | orbit | fault-data |
#         fault-context | fault-piece | deep |
#         silent | clipbox (one process, no mpirun: the clip box on its own and the refusals)
# Exits 77 (skipped) when mpirun is missing.
#
# The bounds, and why (premultiplied linear RGBA, EXR; strata_image_compare MAX MEAN FRACTION):
# a brick face cuts the ray step it falls in into two, each sampled at its own midpoint, where
# the one-process ray takes one sample at the step's midpoint; everything else (the global
# step grid, the fragments, the opaque surfaces, the order of the bricks) is the same, and
# "over" of convex disjoint bricks in visibility order is exact. So only pixels whose ray
# crosses a face inside a volume differ, each by at most about one step's contribution (its
# opacity 1 - exp(-tau dt) times the colour, and the gradient of a shaded volume sampled
# elsewhere), and early termination at 0.998 per brick adds at most 0.002. Measured at
# 160x120: the heart (shaded LIC, a texture that changes within a voxel) on 4 ranks differs in
# 0.6 % of the pixels by more than 1e-4, at most 0.0062, mean 2.7e-6; the shells at most 6e-4.
# The bounds, about three times the heart's: max 0.02, mean 2e-5, 2 % of the pixels.
# Supersampling (the heart ships with samples 4; the supersampled case sets it on the shells)
# changes none of this: the bricks are composited per sub-sample and box filtered after
# compositing (apps/distribute.cpp, with downsample.comp's arithmetic), so each sub-sample is
# the samples-1 case and the mean of sub-samples differs by no more than they do. Measured
# (160x120, samples 4): the heart on 2 ranks at most 0.0023, mean 4.1e-7, 0.10 % of the pixels
# above 1e-4; on 4 ranks at most 0.0066, mean 2.6e-6, 0.81 %; the shells on 2 and 4 ranks at
# most 5.1e-4, with samples 9 on 3 ranks 4.7e-4.
set -euo pipefail
strata=$1
compare=$2
source_dir=$3
case_name=$4
if [ "$case_name" != clipbox ] && ! command -v mpirun >/dev/null; then
    echo "SKIP: mpirun not found (Debian: openmpi-bin)"
    exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi=(timeout 240 mpirun --oversubscribe --allow-run-as-root)
fail() { echo "FAIL: $*"; exit 1; }
source "$(dirname "$0")/mpi_test_support.sh"
bounds=(0.02 2e-5 0.02)
# The ball of the pieces case: every ray through the ball crosses brick faces inside finely
# layered translucent shells, so more pixels differ (by the same one-step bound): measured at
# 96^3, 120x90, 2 to 16 ranks, at most 0.0018, mean 1.4e-5, 2.3 to 2.9 % of the pixels above
# 1e-4 (the same with every rank reading the whole file). Bounds: 0.006, 5e-5, 8 %.
pieces_bounds=(0.006 5e-5 0.08)

# render NAME RANKS ARGS...: RANKS 0 is one process without MPI and without --distribute.
render() {
    local name=$1 ranks=$2
    shift 2
    if [ "$ranks" -eq 0 ]; then
        "$strata" run "$@" -o "$work/$name" >"$work/$name.log" 2>&1 ||
            { cat "$work/$name.log"; fail "$name: one process failed"; }
    else
        "${mpi[@]}" -n "$ranks" "$strata" run "$@" --distribute data --mpi-timeout 60 \
            -o "$work/$name" --stats "$work/$name.json" >"$work/$name.log" 2>&1 ||
            { cat "$work/$name.log"; fail "$name: mpirun -n $ranks failed"; }
    fi
}

# same FILE NAME...: each run's FILE against the one-process run's (in $reference, default
# one), within the bounds.
same() {
    local file=$1
    shift
    for name in "$@"; do
        echo -n "$name $file: "
        "$compare" "$work/${reference:-one}/$file" "$work/$name/$file" "${bounds[@]}" ||
            fail "$name differs from one process beyond the bounds"
    done
}

# stats NAME RANKS METHOD: the job's statistics have every rank's figures.
stats() {
    python3 - "$work/$1.json" "$2" "$3" <<'PY' || fail "$1: statistics"
import json, sys
j = json.load(open(sys.argv[1])); n = int(sys.argv[2]); method = sys.argv[3]
assert j["distribute"] == "data", j["distribute"]
assert [r["rank"] for r in j["ranks"]] == list(range(n)), j["ranks"]
assert j["compositing"] == method, j["compositing"]
for r in j["ranks"]:
    assert r["renderMs"] > 0 and r["compositeMs"] >= 0, r
    assert len(r["brick"]) == 2 and all(lo < hi for lo, hi in zip(*r["brick"])), r["brick"]
    assert r["brickWork"] > 0, r
    assert (r["compositeBytesSent"] > 0) == (n > 1), r
for key in ("imbalance", "renderImbalance", "fragmentImbalance", "voxelImbalance", "workImbalance"):
    assert j[key] >= 1.0, (key, j[key])
# The split balances the work points: the largest share is within 10 % of the mean.
assert j["workImbalance"] < 1.1, j["workImbalance"]
PY
}

# pieces NAME PROCESSORS SOURCE RANKS RATIO in-part|cropped: the job ran in pieces (the split from the
# sources' headers), SOURCE read only its piece on every rank (in part, or read whole and
# cropped), no rank holding more than 2.5
# times its share of the whole grid's voxels (the ghost layers: 3 to 4 voxels on each side,
# 2.3 times the share of a 32x32x16 brick of the 64^3 ball on 16 ranks), and compositing sent
# at most RATIO of the uncompressed bytes (active-pixel compression).
pieces() {
    python3 - "$work/$1.json" "$2" "$3" "$4" "$5" "$6" <<'PY' || fail "$1: pieces"
import json, sys
j = json.load(open(sys.argv[1])); processors = sys.argv[2].split(","); source = sys.argv[3]
n = int(sys.argv[4]); ratio = float(sys.argv[5]); in_part = sys.argv[6] == "in-part"
sent = raw = 0
for r in j["ranks"]:
    assert r["splitFrom"] == "headers", r["splitFrom"]
    assert r["pieceProcessors"] == processors, r["pieceProcessors"]
    p = r["pieces"][source]
    assert p["readInPart"] == in_part, p
    whole = p["wholeDimensions"][0] * p["wholeDimensions"][1] * p["wholeDimensions"][2]
    mine = p["dimensions"][0] * p["dimensions"][1] * p["dimensions"][2]
    assert mine <= 2.5 * whole / n, (r["rank"], mine, whole)
    assert r["peakResidentBytes"] > 0, r
    sent += r["compositeBytesSent"]; raw += r["compositeUncompressedBytes"]
assert raw > 0 and sent <= ratio * raw, (sent, raw)
print(f"{sys.argv[1]}: pieces on {n} ranks; compositing sent {sent / raw:.3f} of the uncompressed bytes")
PY
}

# ball FILE N: a uint8 NRRD of N^3 voxels, concentric shells (bench/ball_nrrd.py).
ball() {
    /usr/bin/python3 "$source_dir/bench/ball_nrrd.py" "$1" "$2"
}

shells=("$source_dir/tests/mpi/shells.json")
case $case_name in
heart)
    # Every input in pieces: the anatomy and its iso-surface (the vessel), the flow and its LIC
    # (the top speed and the contrast statistics agreed by the ranks), the noise whole on every
    # rank. Measured: 2 ranks at most 0.0051, 4 ranks 0.0072, 8 ranks 0.0085 (mean 5.6e-6,
    # 1.1 % of the pixels above 1e-4), within the bounds above.
    ws=("$source_dir/workspaces/heart.json" --size 160x120 --set heart.format=exr)
    render one 0 "${ws[@]}"
    render n2 2 "${ws[@]}"
    render n4 4 "${ws[@]}"
    render n8 8 "${ws[@]}"
    same heart.exr n2 n4 n8
    stats n4 4 "binary swap"
    pieces n8 anatomy,vessel,vesselLook,flow,noise,lic,licLook anatomy 8 0.25 cropped
    ;;
pieces)
    # A uint8 NRRD ball read in pieces (row by row), its iso-surface per brick and a styled
    # transparent volume, on 2 to 8 ranks (6: radix-k 3x2) and, oversubscribed, 16.
    ball "$work/ball.nrrd" 64
    ws=("$source_dir/bench/mpi_pieces.json" --set "source.file=$work/ball.nrrd" --size 120x90
        --set pieces.format=exr)
    render one 0 "${ws[@]}"
    for n in 2 4 6 8 16; do render "n$n" "$n" "${ws[@]}"; done
    bounds=("${pieces_bounds[@]}")
    same pieces.exr n2 n4 n6 n8 n16
    stats n6 6 "radix-k 3x2"
    stats n16 16 "binary swap"
    for n in 2 4 6 8 16; do
        pieces "n$n" source,shells,shellsLook,look source "$n" 0.25 in-part
    done
    # The same voxels as VTK XML image data (zlib, written by VolumeWriter), read in part
    # through VTK's reader, and as MetaImage (LOCAL raw), read row by row: on 4 ranks the
    # image is the NRRD's, bit for bit.
    cat >"$work/convert.json" <<JSON
{"strata": 1, "processors": [
  {"id": "source", "type": "VolumeSource", "properties": {"file": "$work/ball.nrrd"}},
  {"id": "ball", "type": "VolumeWriter", "properties": {"file": "ball.vti"}}],
 "connections": [["source.volume", "ball.volume"]]}
JSON
    "$strata" run "$work/convert.json" -o "$work" >"$work/convert.log" 2>&1 ||
        { cat "$work/convert.log"; fail "the ball as .vti"; }
    python3 - "$work/ball.nrrd" "$work/ball.mha" <<'PY'
import re, sys
data = open(sys.argv[1], "rb").read()
end = data.index(b"\n\n") + 2
head = data[:end].decode()
n = re.search(r"sizes: (.*)", head).group(1); step = re.search(r"spacings: (.*)", head).group(1)
open(sys.argv[2], "wb").write(
    f"ObjectType = Image\nNDims = 3\nDimSize = {n}\nElementType = MET_UCHAR\n"
    f"ElementSpacing = {step}\nBinaryData = True\nElementDataFile = LOCAL\n".encode()
    + data[end:])
PY
    bounds=(0 0 0)
    for format in vti mha; do
        render "$format" 4 "${ws[@]}" --set "source.file=$work/ball.$format"
        pieces "$format" source,shells,shellsLook,look source 4 0.25 in-part
        reference=n4 same pieces.exr "$format"
    done
    ;;
shells)
    # With a sweep of the background, also to transparent (it is applied once, after
    # compositing, whatever value each item gives it), and of an iso value (new meshes: the
    # bricks are split again).
    sweep=(--sweep 'compose.background=[0.05,0.05,0.07,1],[0,0,0,0]' --sweep inner.isoValue=330,420)
    render one 0 "${shells[@]}" "${sweep[@]}"
    render n2 2 "${shells[@]}" "${sweep[@]}"
    render n4 4 "${shells[@]}" "${sweep[@]}"
    for bg in 0.05_0.05_0.07_1 0_0_0_0; do
        for iso in 330 420; do
            same "shells_compose.background=${bg}_inner.isoValue=$iso.exr" n2 n4
        done
    done
    stats n4 4 "binary swap"
    ;;
supersampled)
    # samples 4 and 9 (2x2 and 3x3 sub-samples a pixel): the bricks composited per sub-sample,
    # box filtered on rank 0; binary swap (2, 4 ranks) and direct send (3 ranks).
    render one 0 "${shells[@]}" --set collect.samples=4
    render n2 2 "${shells[@]}" --set collect.samples=4
    render n4 4 "${shells[@]}" --set collect.samples=4
    same shells.exr n2 n4
    stats n4 4 "binary swap"
    render one9 0 "${shells[@]}" --set collect.samples=9
    render n3-9 3 "${shells[@]}" --set collect.samples=9
    reference=one9 same shells.exr n3-9
    stats n3-9 3 "direct send"
    ;;
inside)
    # The eye inside the volume and among the shells: bricks on both sides of it.
    camera='collect.camera={"projection":"perspective","from":[135.0,100.0,22.0],"to":[170.0,104.0,23.0],"up":[0,0,1],"fovY":70,"near":0.5,"far":2000}'
    render one 0 "${shells[@]}" --set "$camera"
    render n3 3 "${shells[@]}" --set "$camera"
    render n4 4 "${shells[@]}" --set "$camera"
    same shells.exr n3 n4
    stats n3 3 "direct send"
    ;;
edgeon)
    # Orthographic along z: every split of x or y (the scene's long sides) is seen edge-on, its
    # face a line of pixels whose rays run inside the plane (they belong to one brick only).
    camera='collect.camera={"projection":"orthographic","from":[137.5,104.0,200.0],"to":[137.5,104.0,23.0],"up":[0,1,0],"height":60,"near":0.5,"far":2000}'
    # One rank too: its one brick is the whole space, so the image is one process's, bit
    # for bit (the bound holds trivially; the test's output shows max 0).
    render one 0 "${shells[@]}" --set "$camera"
    render n1 1 "${shells[@]}" --set "$camera"
    render n4 4 "${shells[@]}" --set "$camera"
    same shells.exr n1 n4
    ;;
orbit)
    # Several frames: the camera moves round the bricks, so their visibility order changes; one
    # progress line per frame for the job.
    anim=(--orbit 4 --frames 1:4:2)
    render one 0 "${shells[@]}" "${anim[@]}"
    render n4 4 "${shells[@]}" "${anim[@]}"
    same shells_0001.exr n4
    same shells_0003.exr n4
    for k in 1 2; do
        [ "$(grep -c "^frame $k/2 " "$work/n4.log")" -eq 1 ] ||
            { cat "$work/n4.log"; fail "progress line 'frame $k/2' not exactly once"; }
    done
    # Early fragment discarding while the camera moves: each brick discards behind its own
    # opaque-enough depth of the last frame, which is never nearer than the whole image's, so
    # a brick discards no more than one process does (measured at frame 3: one process's mean
    # error 3.7e-4, the 4 bricks' 1.4e-6).
    discard=(--set collect.earlyDiscard=true --interactive)
    render n4-discard 4 "${shells[@]}" "${anim[@]}" "${discard[@]}"
    python3 - "$work/n4-discard.json" <<'PY' || fail "n4-discard: nothing discarded"
import json, sys
j = json.load(open(sys.argv[1]))
discarded = sum(p.get("statistics", {}).get("discardedFragments", 0)
                for r in j["ranks"] for f in r["frames"] for p in f["ran"])
assert discarded > 0, discarded
print("fragments discarded by the bricks:", discarded)
PY
    # The mean bound of one process's discarding (docs/early_discard.md: what hides behind a
    # 0.99-opaque pixel, silhouettes moved by a pixel) holds for the bricks too.
    echo -n "4 ranks, discarding: "
    "$compare" "$work/one/shells_0003.exr" "$work/n4-discard/shells_0003.exr" 1 0.01 1 ||
        fail "4 ranks with discarding beyond the bound"
    ;;
deep)
    # Each rank writes its brick's deep image (deep_carotid_rank<r>.exr, no deep_carotid.exr):
    # a brick's samples lie in its own stretch of every ray, so oiiotool's --deepmerge of the
    # four files, flattened, is the composite rank 0 wrote (the flatten's float rounding: 1e-5),
    # and within the data-parallel bounds of one process's flat image.
    command -v oiiotool >/dev/null || { echo "SKIP: oiiotool not found"; exit 77; }
    ws=("$source_dir/workspaces/examples/deep_carotid.json" --size 64x48)
    render one 0 "${ws[@]}"
    render n4 4 "${ws[@]}"
    [ ! -e "$work/n4/deep_carotid.exr" ] || fail "a deep file without a rank"
    for r in 0 1 2 3; do
        [ -s "$work/n4/deep_carotid_rank$r.exr" ] || fail "no deep file of rank $r"
    done
    d="$work/n4/deep_carotid_rank"
    oiiotool "${d}0.exr" "${d}1.exr" --deepmerge "${d}2.exr" --deepmerge "${d}3.exr" \
        --deepmerge --flatten -o "$work/n4/merged.exr" || fail "oiiotool could not merge them"
    echo -n "merged deep files against the composite: "
    "$compare" "$work/n4/deep_carotid_flat.exr" "$work/n4/merged.exr" 1e-5 1e-6 0 ||
        fail "the merged deep files are not the composite"
    same deep_carotid_flat.exr n4
    # Supersampled deep pixels are exact to flatten but not to merge: refused, nothing written.
    set +e
    "${mpi[@]}" -n 2 "$strata" run "${ws[@]}" --set collect.samples=4 --distribute data \
        -o "$work/s4" >"$work/s4.log" 2>&1
    rc=$?
    set -e
    [ $rc -ne 0 ] || fail "a supersampled data-parallel deep output was written"
    grep -q "the deep output of a data-parallel run needs samples 1" "$work/s4.log" ||
        { cat "$work/s4.log"; fail "no message for the supersampled deep output"; }
    [ -z "$(ls "$work/s4"/*.exr 2>/dev/null)" ] || fail "files written: $(ls "$work/s4")"
    ;;
fault-data | fault-context | fault-piece)
    # Rank 1 cannot open its data file (or its OpenGL context): the job fails with rank 1's
    # message, nobody waits for it, and no image is written. fault-piece: rank 1 cannot open
    # the heart's flow, which it reads for the split, before the inputs; ranks 0 and 2 are then
    # inside LicVolume's agreement on the field's top speed, waiting for rank 1's values, and
    # must learn of the failure there (MpiJob::reduce) rather than wait for --mpi-timeout.
    args=(run "${shells[@]}" --distribute data --mpi-timeout 60 -o "$work/out")
    if [ "$case_name" = fault-data ]; then
        bad=("$strata" "${args[@]}" --set anatomy.file=missing.vtk)
        expected="rank 1: .*missing.vtk"
    elif [ "$case_name" = fault-piece ]; then
        args=(run "$source_dir/workspaces/heart.json" --size 64x48 --distribute data
              --mpi-timeout 60 -o "$work/out")
        bad=("$strata" "${args[@]}" --set flow.file=missing.vti)
        expected="rank 1: .*missing.vti"
    else
        bad=(env -u DISPLAY -u WAYLAND_DISPLAY STRATA_GL=window "$strata" "${args[@]}")
        expected="rank 1: .*GLFW window: cannot initialise GLFW"
    fi
    set +e
    "${mpi[@]}" -n 1 "$strata" "${args[@]}" : -n 1 "${bad[@]}" : -n 1 "$strata" "${args[@]}" \
        >"$work/log" 2>&1
    rc=$?
    set -e
    cat "$work/log"
    [ $rc -ne 0 ] && [ $rc -ne 124 ] || fail "exit code $rc, expected a failure and no time-out"
    grep -q "^strata: error: $expected" "$work/log" || fail "no message naming rank 1"
    grep -q "^strata: 1 of 3 ranks failed; the other 2 stopped with them" "$work/log" ||
        fail "no summary"
    [ "$(grep -c "^strata: error:" "$work/log")" -eq 1 ] || fail "more than rank 1's error"
    [ ! -e "$work/out" ] || [ -z "$(ls -A "$work/out")" ] ||
        fail "files written: $(ls -A "$work/out" | tr '\n' ' ')"
    # The others learnt of the failure instead of waiting for --mpi-timeout (600 s here): no
    # rank gave up on a silent one.
    ! grep -q "no word from rank" "$work/log" || fail "a rank waited for the failed one"
    ;;
silent)
    # Rank 1 stops (SIGSTOP) in the middle of an orbit: rank 0 must give up after
    # --mpi-timeout at the frame's agreement (or in a compositing round) and end the job.
    long=(run "${shells[@]}" --distribute data --size 48x36 --orbit 300 --mpi-timeout 4)
    timeout 120 mpirun --oversubscribe --allow-run-as-root "${rank_options[@]}" -n 2 "$strata" "${long[@]}" \
        -o "$work/out" >"$work/log" 2>&1 &
    job=$!
    stop_rank_one "$work/out/shells_0001.exr" "--orbit 300 --mpi-timeout 4" || { kill $job; fail "rank 1 not found"; }
    set +e
    wait $job
    rc=$?
    set -e
    kill -CONT "$stopped" 2>/dev/null || true
    grep -v "^frame\|^wrote" "$work/log" || true
    [ $rc -ne 0 ] && [ $rc -ne 124 ] || fail "exit code $rc with a stopped rank"
    grep -q "^strata: error: rank 0: no word from rank(s) 1 for 4 s (--mpi-timeout)" "$work/log" ||
        fail "no time-out message"
    ;;
clipbox)
    # A box holding the whole scene renders the unclipped image, bit for bit; half of it less.
    render one 0 "${shells[@]}"
    render all 0 "${shells[@]}" --set 'collect.clipBox=[0,0,-100,300,300,200]'
    render half 0 "${shells[@]}" --set 'collect.clipBox=[0,0,-100,137.5,300,200]'
    echo -n "whole box: "
    "$compare" "$work/one/shells.exr" "$work/all/shells.exr" 0 0 0 || fail "a box round everything clips"
    # --distribute data without a launcher: one brick, the whole space, the same image.
    "$strata" run "${shells[@]}" --distribute data -o "$work/data1" >"$work/data1.log" 2>&1 ||
        { cat "$work/data1.log"; fail "--distribute data on one process failed"; }
    echo -n "--distribute data, one process: "
    "$compare" "$work/one/shells.exr" "$work/data1/shells.exr" 0 0 0 || fail "one brick differs"
    # Supersampled, one brick: composited per sub-sample (nothing to composite with) and box
    # filtered on the CPU as downsample.comp does on the GPU: the same image, bit for bit.
    render ss4 0 "${shells[@]}" --set collect.samples=4
    "$strata" run "${shells[@]}" --set collect.samples=4 --distribute data -o "$work/data1-ss4" \
        >"$work/data1-ss4.log" 2>&1 ||
        { cat "$work/data1-ss4.log"; fail "--distribute data with samples 4 on one process failed"; }
    echo -n "--distribute data, samples 4, one process: "
    "$compare" "$work/ss4/shells.exr" "$work/data1-ss4/shells.exr" 0 0 0 ||
        fail "one supersampled brick differs"
    echo -n "half box: "
    if "$compare" "$work/one/shells.exr" "$work/half/shells.exr" 0.05 1 1; then
        fail "half of the scene clipped away changed little"
    fi
    # Refusals, each naming the property and the value (exit 1: runtime; 2: usage).
    expect() {  # CODE MESSAGE ARGS...
        local code=$1 message=$2
        shift 2
        set +e
        "$strata" run "$@" -o "$work/refused" >"$work/refused.log" 2>&1
        local rc=$?
        set -e
        [ $rc -eq "$code" ] || { cat "$work/refused.log"; fail "exit $rc, expected $code"; }
        grep -qF -- "$message" "$work/refused.log" || { cat "$work/refused.log"; fail "no '$message'"; }
    }
    expect 1 "FragmentCollector 'collect': clipBox [1, 2, 3] has 3 numbers, expected 6 ([xmin, ymin, zmin, xmax, ymax, zmax]) or none" \
        "${shells[@]}" --set 'collect.clipBox=[1,2,3]'
    expect 1 "FragmentCollector 'collect': clipBox [0, 0, 0, 1, -1, 1]: each minimum must be below its maximum" \
        "${shells[@]}" --set 'collect.clipBox=[0,0,0,1,-1,1]'
    expect 2 "--distribute data: FragmentCollector 'collect' sets a clipBox; the bricks are the clip boxes here" \
        "${shells[@]}" --distribute data --set 'collect.clipBox=[0,0,0,1,1,1]'
    [ ! -e "$work/refused" ] || [ -z "$(ls -A "$work/refused")" ] || fail "a refused run wrote files"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "PASS: $case_name"
