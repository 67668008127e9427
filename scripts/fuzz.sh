#!/usr/bin/env bash
# Builds the fuzz targets for libFuzzer in build-fuzz/ (clang, STRATA_FUZZ: the project's
# libraries with coverage, ASan and UBSan) and runs each for SECONDS (default 600).
#
#   bash scripts/fuzz.sh [SECONDS] [TARGET...]        TARGET: workspace, nrrd, ... (default: all)
#
# Each target fuzzes build-fuzz/corpus/<target>/, seeded from fuzz/seeds/<target>/ and, for the
# workspace target, the shipped workspaces; the corpus grows from run to run. The regression
# inputs (fuzz/regressions/<target>/) are left out, since one that still crashes would stop
# libFuzzer while it loads the corpus; the ctest replay tests (label fuzz) run them, and so does
# build-fuzz/fuzz/fuzz_<target> fuzz/regressions/<target>/*.
#
# Findings go to build-fuzz/artifacts/<target>/ (crash-*, leak-*, oom-*, timeout-*, slow-unit-*),
# with libFuzzer's log next to them (<target>.log). libFuzzer stops at a finding; the script then
# starts it again for the time left (at most STRATA_FUZZ_RESTARTS times, default 10), so that one
# shallow bug does not end the run. Ends with one line per target: corpus size, executions,
# exec/s and findings, from libFuzzer's final statistics (-print_final_stats=1) summed over its
# restarts.
#
# Environment: STRATA_FUZZ_NO_BUILD=1 (use build-fuzz/ as it is: for several runs of this
# script at once, one target each, after one build), STRATA_JOBS (build parallelism, default:
# the number of cores), STRATA_FUZZ_MAX_LEN (largest input in bytes, default 4096),
# STRATA_FUZZ_RESTARTS.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${1:-600}
if [ $# -gt 0 ]; then shift; fi
all=(workspace nrrd metaimage opendx cube pdb obj ply vtk_volume vtk_mesh vti vtp vtu png exr)
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=("${all[@]}"); fi
for t in "${targets[@]}"; do
    if [[ ! " ${all[*]} " == *" $t "* ]]; then
        echo "fuzz: unknown target '$t' (targets: ${all[*]})" >&2
        exit 2
    fi
done
jobs=${STRATA_JOBS:-$(nproc)}
max_len=${STRATA_FUZZ_MAX_LEN:-4096}
restarts=${STRATA_FUZZ_RESTARTS:-10}

if [ -z "${STRATA_FUZZ_NO_BUILD:-}" ]; then
    bash scripts/setup.sh
    cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DSTRATA_FUZZ=ON \
        -DSTRATA_BUILD_TESTS=OFF -DSTRATA_BUILD_BENCH=OFF
    cmake --build build-fuzz --parallel "$jobs" --target "${targets[@]/#/fuzz_}"
fi

export ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizer.supp"
export UBSAN_OPTIONS="suppressions=$root/scripts/ubsan.supp:print_stacktrace=1:halt_on_error=1"

# Seeds larger than max_len would be cut by libFuzzer; none of the checked-in ones is.
seed_corpus() {
    local t=$1 corpus=$2
    # Not fuzz/regressions/<target>: an input that still crashes would stop libFuzzer while
    # it loads the corpus, every time. The replay tests (ctest -L fuzz) run those.
    local sources=("fuzz/seeds/$t")
    if [ "$t" = workspace ]; then
        sources+=(workspaces workspaces/examples workspaces/tools)
        for c in tests/regression/cases/*/; do sources+=("$c"); done
    fi
    for s in "${sources[@]}"; do
        [ -d "$s" ] || continue
        find "$s" -maxdepth 1 -type f ! -name '.*' -size -"$((max_len + 1))"c -print0 |
            while IFS= read -r -d '' f; do
                # Named after the content, as libFuzzer names its own units, so reseeding
                # never duplicates.
                cp -n "$f" "$corpus/seed-$(sha1sum "$f" | cut -c1-40)"
            done
    done
}

# stat::<name> from a log, summed over the restarts' final statistics.
sum_stat() { awk -v k="stat::$1:" '$1 == k { s += $2 } END { print s + 0 }' "$2"; }

summary=()
for t in "${targets[@]}"; do
    corpus=build-fuzz/corpus/$t
    artifacts=build-fuzz/artifacts/$t
    log=build-fuzz/artifacts/$t.log
    mkdir -p "$corpus" "$artifacts"
    seed_corpus "$t" "$corpus"
    : >"$log"
    touch "$log.start"
    start=$(date +%s)
    runs=0
    echo "== fuzz_$t for ${seconds}s (corpus $(find "$corpus" -type f | wc -l) files, log $log)"
    while :; do
        left=$((seconds - ($(date +%s) - start)))
        if [ "$left" -le 0 ] || [ "$runs" -gt "$restarts" ]; then break; fi
        runs=$((runs + 1))
        rc=0
        # -timeout: seconds per input (a hang is a finding); -rss_limit_mb/-malloc_limit_mb:
        # a reader that allocates what a header claims before checking it is a finding too.
        "build-fuzz/fuzz/fuzz_$t" -max_total_time="$left" -max_len="$max_len" -timeout=10 \
            -rss_limit_mb=2048 -malloc_limit_mb=1024 -print_final_stats=1 \
            -artifact_prefix="$artifacts/" "$corpus" >>"$log" 2>&1 || rc=$?
        if [ "$rc" -eq 0 ]; then break; fi
        echo "   finding (exit $rc): $(grep -E '^SUMMARY|^==[0-9]+==ERROR|ERROR: libFuzzer' "$log" | tail -n 1)"
    done
    elapsed=$(($(date +%s) - start))
    execs=$(sum_stat number_of_executed_units "$log")
    per_sec=$((elapsed > 0 ? execs / elapsed : 0))
    # New artifact files of this run, by kind (a finding libFuzzer meets again after a restart
    # has the same name, so it counts once).
    kinds=""
    for kind in crash leak oom timeout slow-unit; do
        n=$(find "$artifacts" -type f -name "$kind-*" -newer "$log.start" | wc -l)
        if [ "$n" -gt 0 ]; then kinds="$kinds $kind $n"; fi
    done
    line=$(printf '%-10s %4ds  corpus %5d files %7d bytes  execs %8d  exec/s %5d  findings:%s' \
        "$t" "$elapsed" "$(find "$corpus" -type f | wc -l)" "$(du -sb "$corpus" | cut -f1)" \
        "$execs" "$per_sec" "${kinds:- none}")
    summary+=("$line")
    echo "$line"
done
echo
echo "== summary ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc) cores)"
printf '%s\n' "${summary[@]}"
