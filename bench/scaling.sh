#!/usr/bin/env bash
# The scaling table's volume-size and depth-complexity axes (docs/benchmarks.md, "Volume size"
# and "Depth complexity"; the image-size and samples axes are measured by hand there).
#
# Volume size: an 8-bit NRRD of N^3 voxels (concentric shells in a ball, written here, attached
# data) read by VolumeSource and ray cast at 400 x 400 with a transfer function that shows the
# shells without stopping the rays early (bench/scaling_volume.json: opacity per voxel, so the
# larger volumes look denser), for N in VOLUMES (default "256 512 1024 1536"): wall time
# and peak resident memory of the whole `strata run` (reading included), the texture bytes and
# bricks from --stats. Depth complexity: the noise blobs of bench/mpi_data_scene.json (a noise
# volume, its translucent iso-surface and its volume rendering) at DEPTH_SIZE (1600x1200) with
# more and more points (POINTS, default "300 600 1200 2400 4800"): fragments, mean and largest
# depth complexity,
# A-buffer bytes, time and peak memory. One run each: a scaling table, not a comparison. The
# volumes are written with numpy (python3-numpy, from scripts/setup.sh; PYTHON picks another).
# Nothing is asserted. Usage: bench/scaling.sh BUILD_DIR
set -euo pipefail
build=$1
strata=$build/apps/strata
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

run() {  # LABEL ARGS... -> $work/LABEL.{json,time}
    local label=$1
    shift
    /usr/bin/time -v "$strata" run "$@" -o "$work/out_$label" --stats "$work/$label.json" \
        >"$work/$label.log" 2>"$work/$label.time" || { cat "$work/$label.log" "$work/$label.time"; exit 1; }
}

for n in ${VOLUMES:-256 512 1024 1536}; do
    "${PYTHON:-/usr/bin/python3}" "$here/bench/ball_nrrd.py" "$work/ball_$n.nrrd" "$n"
    run "volume_$n" "$here/bench/scaling_volume.json" --set "source.file=$work/ball_$n.nrrd"
    rm -f "$work/ball_$n.nrrd"
done
for p in ${POINTS:-300 600 1200 2400 4800}; do
    run "depth_$p" "$here/bench/mpi_data_scene.json" --size "${DEPTH_SIZE:-1600x1200}" --set "noise.points=$p"
done

python3 - "$work" <<'PY'
import glob, json, os, re, sys
work = sys.argv[1]
def measured(label):
    text = open(os.path.join(work, label + ".time")).read()
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text).group(1)
    seconds = sum(float(p) * 60 ** i for i, p in enumerate(reversed(wall.split(":"))))
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1)) / 1024
    stats = {r["id"]: r.get("statistics", {}) for r in
             json.load(open(os.path.join(work, label + ".json")))["run"]["ran"]}
    return seconds, rss, stats
print("| voxels | file (MB) | wall (s) | peak RSS (MB) | texture bytes | bricks |")
print("|---|---|---|---|---|---|")
for path in sorted(glob.glob(os.path.join(work, "volume_*.json")),
                   key=lambda p: int(re.search(r"_(\d+)\.json", p).group(1))):
    n = int(re.search(r"_(\d+)\.json", path).group(1))
    seconds, rss, s = measured(f"volume_{n}")
    c = s["compose"]
    print(f"| {n}³ | {n ** 3 / 1e6:.0f} | {seconds:.1f} | {rss:.0f} | "
          f"{c['volumeTextureBytes']:,} | {c['volumeBricks']} |".replace(",", " "))
print()
print("| noise points | fragments | mean depth complexity (covered) | largest | A-buffer bytes "
      "| wall (s) | peak RSS (MB) |")
print("|---|---|---|---|---|---|---|")
for path in sorted(glob.glob(os.path.join(work, "depth_*.json")),
                   key=lambda p: int(re.search(r"_(\d+)\.json", p).group(1))):
    p = int(re.search(r"_(\d+)\.json", path).group(1))
    seconds, rss, s = measured(f"depth_{p}")
    c, k = s["compose"], s["collect"]
    print(f"| {p} | {c['fragments']:,} | {c['meanDepthComplexityCovered']:.2f} | "
          f"{c['maxDepthComplexity']} | {k['bytesAllocated']:,} | {seconds:.1f} | "
          f"{rss:.0f} |".replace(",", " "))
PY
