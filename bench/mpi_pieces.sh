#!/usr/bin/env bash
# Data-parallel memory with pieces (issue 26): a uint8 ball of N^3 voxels (NRRD raw) with its
# iso-surface and a transparent volume rendering (bench/mpi_pieces.json) at SIZE, on one
# process (plain `strata run`) and under `mpirun --oversubscribe -n R --distribute data`. Per
# run: wall time, every rank's peak resident memory (the job statistics' peakResidentBytes;
# /usr/bin/time -v for the one process), the image's difference to one process, and the bytes
# compositing sent against the uncompressed pieces.
# Usage: bench/mpi_pieces.sh BUILD_DIR [N (640)] [SIZE (400x400)] [RANKS ("4 8 16")]
#        WEAK="1 2 4 8" [WEAK_N=128] adds a weak-scaling table; RANKS "" skips the strong one.
set -euo pipefail
build=${1:?usage: bench/mpi_pieces.sh BUILD_DIR [N] [SIZE] [RANKS]}
n=${2:-640}
size=${3:-400x400}
ranks=${4-4 8 16}
here=$(cd "$(dirname "$0")/.." && pwd)
strata=$build/apps/strata
compare=$build/tests/mpi/strata_image_compare
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if [ -n "$ranks" ]; then  # (not indented: the Python below must start in column 0)
"${PYTHON:-/usr/bin/python3}" "$here/bench/ball_nrrd.py" "$work/ball.nrrd" "$n"
ws=("$here/bench/mpi_pieces.json" --set "source.file=$work/ball.nrrd" --size "$size"
    --set pieces.format=exr)
start=$(date +%s.%N)
/usr/bin/time -v "$strata" run "${ws[@]}" -o "$work/one" --stats "$work/one.json" \
    >"$work/one.log" 2>"$work/one.time" || { cat "$work/one.log" "$work/one.time"; exit 1; }
wall=$(echo "$(date +%s.%N) - $start" | bc)
one=$(awk '/Maximum resident set size/ {print $6 * 1024}' "$work/one.time")
python3 - "$work/one.json" "$one" "$wall" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); one = int(sys.argv[2])
tri = [r.get("statistics", {}).get("triangles") for r in j["run"]["ran"] if r["id"] == "shells"]
print(f"one process: {float(sys.argv[3]):.1f} s, peak {one / 1e6:.0f} MB, iso-surface triangles {tri}")
print("| ranks | wall s | largest rank peak MB | of one process | all ranks MB | voxels read a rank (largest) | read in part | image max diff | pixels > 1e-4 | sent / uncompressed |")
print("|---|---|---|---|---|---|---|---|---|---|")
PY
for r in $ranks; do
    start=$(date +%s.%N)
    timeout 3000 mpirun --oversubscribe --allow-run-as-root -n "$r" "$strata" run "${ws[@]}" \
        --distribute data --mpi-timeout 1200 -o "$work/n$r" --stats "$work/n$r.json" \
        >"$work/n$r.log" 2>&1 || { cat "$work/n$r.log"; exit 1; }
    wall=$(echo "$(date +%s.%N) - $start" | bc)
    diff=$("$compare" "$work/one/pieces.exr" "$work/n$r/pieces.exr" 1 1 1 | head -1)
    python3 - "$work/n$r.json" "$one" "$wall" "$r" "$diff" <<'PY'
import json, re, sys
j = json.load(open(sys.argv[1])); one = int(sys.argv[2]); wall = float(sys.argv[3])
ranks = j["ranks"]; diff = sys.argv[5]
peak = max(r["peakResidentBytes"] for r in ranks); total = sum(r["peakResidentBytes"] for r in ranks)
read = max(r["pieces"]["source"]["bytes"] for r in ranks)
part = all(r["pieces"]["source"]["readInPart"] for r in ranks)
sent = sum(r["compositeBytesSent"] for r in ranks); raw = sum(r["compositeUncompressedBytes"] for r in ranks)
mx = re.search(r"max ([0-9.e+-]+)", diff).group(1); frac = re.search(r"\(([0-9.]+ %)\)", diff).group(1)
print(f"| {sys.argv[4]} | {wall:.1f} | {peak / 1e6:.0f} | {peak / one:.2f} | {total / 1e6:.0f} | {read} | {part} | {mx} | {frac} | {sent / raw:.3f} |")
PY
done

fi

# Weak scaling (WEAK="1 2 4 8"): a ball of WEAK_N x WEAK_N x (WEAK_N R) voxels on R ranks (the
# same voxels per rank; the shells stretched along z), each rank's peak resident memory.
if [ -n "${WEAK:-}" ]; then
    wn=${WEAK_N:-128}
    echo
    echo "weak scaling, ${wn}x${wn}x(${wn} R) voxels, $size:"
    echo "| ranks | voxels | wall s | largest rank peak MB | mean rank peak MB | voxels a rank read (largest) | iso-surface triangles a rank drew (largest) |"
    echo "|---|---|---|---|---|---|---|"
    for r in $WEAK; do
        "${PYTHON:-/usr/bin/python3}" "$here/bench/ball_nrrd.py" "$work/weak.nrrd" "$wn" "$wn" $((wn * r))
        start=$(date +%s.%N)
        timeout 3000 mpirun --oversubscribe --allow-run-as-root -n "$r" "$strata" run \
            "$here/bench/mpi_pieces.json" --set "source.file=$work/weak.nrrd" --size "$size" \
            --distribute data --mpi-timeout 1200 -o "$work/weak$r" --stats "$work/weak$r.json" \
            >"$work/weak$r.log" 2>&1 || { cat "$work/weak$r.log"; exit 1; }
        wall=$(echo "$(date +%s.%N) - $start" | bc)
        python3 - "$work/weak$r.json" "$wall" "$r" "$wn" <<'PY'
import json, sys
j = json.load(open(sys.argv[1])); ranks = j["ranks"]; r = int(sys.argv[3]); wn = int(sys.argv[4])
peaks = [x["peakResidentBytes"] for x in ranks]
read = max(x["pieces"]["source"]["dimensions"][0] * x["pieces"]["source"]["dimensions"][1] *
           x["pieces"]["source"]["dimensions"][2] for x in ranks)
drawn = max(x["drawnTriangles"] for x in ranks)
print(f"| {r} | {wn}x{wn}x{wn * r} | {float(sys.argv[2]):.1f} | {max(peaks) / 1e6:.0f} | "
      f"{sum(peaks) / len(peaks) / 1e6:.0f} | {read} | {drawn} |")
PY
    done
fi
