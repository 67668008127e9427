#!/usr/bin/env bash
# Data-parallel scaling of `strata run --distribute data` under mpirun on this machine
# (docs/distributed.md, "Measured"): strong scaling (the heart, fixed, on 1, 2, 4 ranks), weak
# scaling (a noise volume and its iso-surface that grow with the ranks: 64x64x(64 N) voxels, the
# same per rank) and the compositing cost per rank against the image size (the shells scene of
# tests/mpi/shells.json at 160x120 to 1280x960 on 2, 3 and 4 ranks).
#
# Every job renders an orbit of FRAMES frames (default 8) in one mpirun; the figures are medians
# over its frames after the first (which reads the data, builds the meshes and compiles the
# shaders), of the slowest rank's brick render (capture, resolve and the image's download) and
# the slowest rank's compositing (exchange and blending, after every rank said it is ready),
# with the bytes a rank sends per frame. Wall time is the whole mpirun (start-up, the inputs on
# every rank, shader compilation). A benchmark, not a test: nothing is asserted.
# Usage: bench/mpi_data_scaling.sh BUILD_DIR [FRAMES] [OUT.json]
set -euo pipefail
build=$1
frames=${2:-8}
out=${3:-}
strata=$build/apps/strata
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi=(mpirun --oversubscribe --allow-run-as-root ${LP_NUM_THREADS:+-x LP_NUM_THREADS})

job() {  # LABEL RANKS ARGS... -> $work/LABEL.json (+ "wall" added)
    local label=$1 n=$2
    shift 2
    local start end
    start=$(date +%s.%N)
    "${mpi[@]}" -n "$n" "$strata" run "$@" --orbit "$frames" --distribute data \
        -o "$work/out_$label" --stats "$work/$label.json" >"$work/$label.log" 2>&1 ||
        { cat "$work/$label.log"; exit 1; }
    end=$(date +%s.%N)
    python3 - "$work/$label.json" "$start" "$end" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); j["wall"] = float(sys.argv[3]) - float(sys.argv[2])
json.dump(j, open(sys.argv[1], "w"))
PY
}

heart=("$here/workspaces/heart.json" --size 400x300)
for n in 1 2 4; do job "strong_$n" "$n" "${heart[@]}"; done
for n in 1 2 4; do
    job "weak_$n" "$n" "$here/bench/mpi_data_scene.json" --set "noise.dimensions=[64,64,$((64 * n))]" \
        --set "noise.size=[1,1,$n]" --set "noise.points=$((600 * n))"
done
for size in 160x120 320x240 640x480 1280x960; do
    for n in 2 3 4; do job "image_${size}_$n" "$n" "$here/tests/mpi/shells.json" --size "$size"; done
done

python3 - "$work" "$frames" "$(nproc)" "$out" <<'PY'
import glob, json, os, statistics, sys
work, frames, cores, out = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4]
def figures(label):
    j = json.load(open(os.path.join(work, label + ".json")))
    per_frame = []  # per frame: the records of every rank
    for r in j["ranks"]:
        records = [next(p["statistics"] for p in f["ran"] if p["id"] == "distribute")
                   for f in r["frames"]]
        for k, rec in enumerate(records):
            if len(per_frame) <= k: per_frame.append([])
            per_frame[k].append(rec)
    later = per_frame[1:] or per_frame
    med = lambda xs: statistics.median(xs)
    render = med([max(x["renderMs"] for x in f) for f in later])
    imbalance = med([max(x["renderMs"] for x in f) / (sum(x["renderMs"] for x in f) / len(f))
                     for f in later])
    composite = med([max(x["compositeMs"] for x in f) for f in later])
    sent = med([max(x["compositeBytesSent"] for x in f) for f in later])
    return {"ranks": len(j["ranks"]), "wall": j["wall"], "renderMs": render,
            "imbalance": imbalance, "compositeMs": composite, "bytesPerRank": sent,
            "compositing": j["compositing"], "workImbalance": j["workImbalance"],
            "voxelsPerRank": max(r["volumeVoxels"] for r in j["ranks"]),
            "fragmentsPerRank": max(r["fragments"] for r in j["ranks"]),
            "inputsMs": max(r["inputsMs"] for r in j["ranks"])}
results = {"cores": cores, "frames": frames, "jobs": {}}
for path in sorted(glob.glob(os.path.join(work, "*.json"))):
    label = os.path.basename(path)[:-5]
    results["jobs"][label] = figures(label)
J = results["jobs"]
print(f"# {cores} cores, llvmpipe; medians over frames 1..{frames - 1} of an orbit")
print("\nStrong scaling, workspaces/heart.json at 400x300:\n")
print("| ranks | wall s | inputs ms (slowest) | brick render ms | render imbalance | work imbalance | voxels on the slowest rank | composite ms | bytes sent per rank |")
print("|---|---|---|---|---|---|---|---|---|")
for n in (1, 2, 4):
    f = J[f"strong_{n}"]
    print(f"| {n} | {f['wall']:.1f} | {f['inputsMs']:.0f} | {f['renderMs']:.0f} | {f['imbalance']:.2f} | {f['workImbalance']:.3f} | {f['voxelsPerRank']} | {f['compositeMs']:.1f} | {f['bytesPerRank']:.0f} |")
print("\nWeak scaling, bench/mpi_data_scene.json (64x64x64 voxels per rank) at 400x300:\n")
print("| ranks | voxels | wall s | brick render ms | render imbalance | composite ms | bytes sent per rank |")
print("|---|---|---|---|---|---|---|")
for n in (1, 2, 4):
    f = J[f"weak_{n}"]
    print(f"| {n} | 64x64x{64 * n} | {f['wall']:.1f} | {f['renderMs']:.0f} | {f['imbalance']:.2f} | {f['compositeMs']:.1f} | {f['bytesPerRank']:.0f} |")
print("\nCompositing per frame against the image size (tests/mpi/shells.json), the slowest rank:\n")
print("| image | pixels | ranks | method | composite ms | bytes sent per rank | ns per pixel |")
print("|---|---|---|---|---|---|---|")
for size in ("160x120", "320x240", "640x480", "1280x960"):
    w, h = map(int, size.split("x"))
    for n in (2, 3, 4):
        f = J[f"image_{size}_{n}"]
        print(f"| {size} | {w * h} | {n} | {f['compositing']} | {f['compositeMs']:.2f} | {f['bytesPerRank']:.0f} | {1e6 * f['compositeMs'] / (w * h):.1f} |")
if out:
    json.dump(results, open(out, "w"), indent=1)
PY
