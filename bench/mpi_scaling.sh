#!/usr/bin/env bash
# Frame-parallel scaling of `strata run` under mpirun on this machine (docs/distributed.md):
# strong (a fixed orbit split over 1, 2, 4 ranks) and weak (frames per rank fixed). Prints one
# line per run: ranks, frames, wall seconds, and from rank 0's --stats the slowest rank's render
# time, the imbalance and the bytes sent. Median of REPEAT runs (default 3).
# Usage: bench/mpi_scaling.sh BUILD_DIR [WORKSPACE] [SIZE] [REPEAT]
# LP_NUM_THREADS (llvmpipe's rasteriser threads per process; default: one per core) is passed
# to every rank when set.
set -euo pipefail
build=$1
workspace=${2:-workspaces/heart_tubes.json}
size=${3:-200x150}
repeat=${4:-3}
strata=$build/apps/strata
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

one() {  # ranks frames -> "wall slowest_render_ms imbalance bytes"
    local n=$1 frames=$2
    local start end
    start=$(date +%s.%N)
    mpirun --oversubscribe --allow-run-as-root ${LP_NUM_THREADS:+-x LP_NUM_THREADS} -n "$n" "$strata" run "$workspace" --size "$size" \
        --orbit "$frames" -o "$work/out" --stats "$work/stats.json" >/dev/null 2>&1
    end=$(date +%s.%N)
    python3 - "$work/stats.json" "$start" "$end" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
wall = float(sys.argv[3]) - float(sys.argv[2])
slowest = max(r["renderMs"] for r in j["ranks"])
sent = sum(r["bytesSent"] for r in j["ranks"])
print(f"{wall:.2f} {slowest:.0f} {j['imbalance']:.3f} {sent}")
PY
}

median() {  # ranks frames
    for _ in $(seq 1 "$repeat"); do one "$1" "$2"; done | sort -n | awk -v r="$repeat" 'NR == int((r + 1) / 2)'
}

echo "# $(nproc) cores; $workspace at $size; median of $repeat runs; LP_NUM_THREADS=${LP_NUM_THREADS:-unset}"
echo "# kind ranks frames wall_s slowest_render_ms imbalance bytes_sent"
for n in 1 2 4; do echo "strong $n 24 $(median $n 24)"; done
for n in 1 2 4; do echo "weak $n $((8 * n)) $(median $n $((8 * n)))"; done
