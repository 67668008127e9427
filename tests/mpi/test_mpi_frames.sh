#!/usr/bin/env bash
# strata run under mpirun on this machine (issue 16): frame-parallel batches write exactly the
# files of a one-process run, bit for bit; a failing rank is named with its frame while the
# others finish; a rank that stops answering aborts the job within --mpi-timeout.
# Usage: test_mpi_frames.sh STRATA SOURCE_DIR CASE   (CASE: match | fail | usage | silent)
# Exits 77 (skipped) when mpirun is missing.
set -euo pipefail
strata=$1
source_dir=$2
case_name=$3
if ! command -v mpirun >/dev/null; then
    echo "SKIP: mpirun not found (Debian: openmpi-bin)"
    exit 77
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi=(mpirun --oversubscribe --allow-run-as-root)
# Small and quick: a mesh and a volume, 48x36, six orbit frames.
args=(run "$source_dir/workspaces/heart_tubes.json" --size 48x36 --orbit 6 --mpi-timeout 60)
fail() { echo "FAIL: $*"; exit 1; }
source "$(dirname "$0")/mpi_test_support.sh"

# Every file of folder $1 equal, byte for byte, to the one of the same name in folder $2, and
# the same names in both.
same_files() {
    local a=$1 b=$2
    [ "$(ls -A "$a")" = "$(ls -A "$b")" ] || fail "files differ: $(ls -A "$a" | tr '\n' ' ') vs $(ls -A "$b" | tr '\n' ' ')"
    for f in "$a"/*; do
        cmp -s "$f" "$b/$(basename "$f")" || fail "$(basename "$f") differs between $a and $b"
    done
}

case $case_name in
match)
    # Frames and a sweep together: part of the orbit, two opacities, 6 items.
    batch=(--frames 1:6:2 --sweep tubesLook.opacity=0.5,1)
    "$strata" "${args[@]}" "${batch[@]}" -o "$work/one" >"$work/one.log" 2>&1 ||
        { cat "$work/one.log"; fail "one process failed"; }
    [ "$(ls "$work/one" | wc -l)" -eq 6 ] || fail "one process wrote $(ls "$work/one")"
    for n in 2 3; do
        timeout 300 "${mpi[@]}" -n $n "$strata" "${args[@]}" "${batch[@]}" -o "$work/n$n" \
            --stats "$work/n$n.json" >"$work/n$n.log" 2>&1 ||
            { cat "$work/n$n.log"; fail "mpirun -n $n failed"; }
        same_files "$work/one" "$work/n$n"
        # One progress line for the job, from rank 0: "frame k/6" for k = 1..6, once each.
        for k in 1 2 3 4 5 6; do
            [ "$(grep -c "^frame $k/6 " "$work/n$n.log")" -eq 1 ] ||
                { cat "$work/n$n.log"; fail "-n $n: progress line 'frame $k/6' not exactly once"; }
        done
        python3 - "$work/n$n.json" $n <<'PY' || fail "-n $n: statistics"
import json, sys
j = json.load(open(sys.argv[1])); n = int(sys.argv[2])
assert j["distribute"] == "frames", j["distribute"]
assert [r["rank"] for r in j["ranks"]] == list(range(n)), j["ranks"]
assert sum(r["items"] for r in j["ranks"]) == 6
assert all(r["renderMs"] > 0 and r["bytesSent"] >= 0 for r in j["ranks"])
assert j["imbalance"] >= 1.0
PY
        echo "ok: mpirun -n $n wrote the one-process files, bit for bit"
    done
    ;;
fail)
    # Rank 1 cannot open its OpenGL context (a window platform without a display).
    set +e
    timeout 300 "${mpi[@]}" -n 1 "$strata" "${args[@]}" -o "$work/out" : \
        -n 1 env -u DISPLAY -u WAYLAND_DISPLAY STRATA_GL=window "$strata" "${args[@]}" -o "$work/out" : \
        -n 1 "$strata" "${args[@]}" -o "$work/out" >"$work/log" 2>&1
    rc=$?
    set -e
    cat "$work/log"
    [ $rc -ne 0 ] && [ $rc -ne 124 ] || fail "exit code $rc, expected a failure and no time-out"
    grep -q "^strata: error: rank 1, frame 1: .*GLFW window: cannot initialise GLFW.*(not written: frame 1, frame 4)" "$work/log" ||
        fail "no message naming rank 1 and frame 1"
    grep -q "^strata: 1 of 3 ranks failed; the others finished" "$work/log" || fail "no summary"
    # Ranks 0 and 2 finished their frames; rank 1's are absent, and nothing half-written.
    [ "$(ls -A "$work/out" | tr '\n' ' ')" = "heart_tubes_0000.png heart_tubes_0002.png heart_tubes_0003.png heart_tubes_0005.png " ] ||
        fail "files: $(ls -A "$work/out" | tr '\n' ' ')"
    ;;
usage)
    # The same usage error on every rank reads once, as on one process.
    set +e
    timeout 300 "${mpi[@]}" -n 2 "$strata" "${args[@]}" --frames 0:9 -o "$work/out" >"$work/log" 2>&1
    rc=$?
    set -e
    cat "$work/log"
    [ $rc -eq 2 ] || fail "exit code $rc, expected 2"
    [ "$(grep -c "^strata: usage error: --frames '0:9': the animation has 6 frames" "$work/log")" -eq 1 ] ||
        fail "the usage error is not there exactly once"
    [ ! -e "$work/out" ] || [ -z "$(ls -A "$work/out")" ] || fail "files written"
    ;;
silent)
    # Rank 1 stops (SIGSTOP) after its first frame: rank 0 must give up after --mpi-timeout
    # and end the job, instead of waiting forever.
    long=(run "$source_dir/workspaces/heart_tubes.json" --size 32x24 --orbit 200 --mpi-timeout 4)
    "${mpi[@]}" -n 2 "$strata" "${long[@]}" -o "$work/out" >"$work/log" 2>&1 &
    job=$!
    stop_rank_one "$work/out/heart_tubes_0001.png" "--orbit 200 --mpi-timeout 4" || { kill $job; fail "rank 1 not found"; }
    set +e
    timeout 120 tail --pid=$job -f /dev/null
    wait $job
    rc=$?
    set -e
    kill -CONT "$stopped" 2>/dev/null || true
    cat "$work/log" | grep -v "^frame\|^wrote" || true
    [ $rc -ne 0 ] || fail "exit code 0 with a stopped rank"
    grep -q "^strata: error: rank 0: no word from rank(s) 1 for 4 s (--mpi-timeout); aborting the job" "$work/log" ||
        fail "no time-out message"
    ;;
*)
    fail "unknown case $case_name"
    ;;
esac
echo "PASS: $case_name"
