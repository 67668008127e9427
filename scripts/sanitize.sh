#!/usr/bin/env bash
# Builds build-asan/ with AddressSanitizer and UndefinedBehaviorSanitizer (STRATA_SANITIZE,
# RelWithDebInfo) and runs the whole test suite under them, fuzz replay tests included. Leaks
# that belong to the Mesa driver, LLVM, EGL, VTK or OpenImageIO are suppressed by
# scripts/sanitizer.supp (each entry says why); anything else fails its test. Ends with a few
# lines per failed test: its name, the sanitizer's summary (or its first failed assertion) and
# the top frames of the report's stack.
#
#   bash scripts/sanitize.sh [CTEST ARGUMENTS...]     e.g. -L unit, -R Workspace
#
# STRATA_JOBS sets the build and test parallelism (default: the number of cores). Expect the
# suite to take several times as long as the plain one (docs/reliability.md).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
jobs=${STRATA_JOBS:-$(nproc)}
bash scripts/setup.sh
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSTRATA_SANITIZE=ON \
    -DSTRATA_BUILD_BENCH=OFF -DSTRATA_BUILD_FUZZ=ON
cmake --build build-asan --parallel "$jobs"

# halt_on_error: the first report fails the test. detect_leaks: LeakSanitizer at exit.
# max_allocation_size_mb: a single allocation above 2 GiB fails (as the replay driver's
# address-space limit and libFuzzer's memory limit do elsewhere) instead of being attempted on a
# shared machine; allocator_may_return_null: such a malloc returns NULL, as glibc's does for an
# impossible size, so that code checking for it (VTK's arrays) runs as it does without ASan.
# operator new still reports it: under ASan it never throws std::bad_alloc.
# fast_unwind_on_malloc=0 would give full allocation stacks through the system libraries, which
# are built without frame pointers, but makes the GL tests many times slower; the suppressions
# match the top frames, which fast unwinding does record (the PNG replay test, whose leak starts
# below libstdc++, unwinds fully: fuzz/CMakeLists.txt).
asan=detect_leaks=1:halt_on_error=1:check_initialization_order=1:strict_string_checks=1
export ASAN_OPTIONS="$asan:max_allocation_size_mb=2048:allocator_may_return_null=1"
export LSAN_OPTIONS="suppressions=$root/scripts/sanitizer.supp:print_suppressions=1"
export UBSAN_OPTIONS="suppressions=$root/scripts/ubsan.supp:print_stacktrace=1:halt_on_error=1"

status=0
ctest --test-dir build-asan --output-on-failure --timeout 3600 -j "$jobs" "$@" || status=$?

# LastTest.log holds each test's output between "Output:" and "<end of output>".
log=build-asan/Testing/Temporary/LastTest.log
echo
echo "== sanitizer findings (from $log)"
awk '
    /^[0-9]+\/[0-9]+ Test: / { name = $3; summary = failure = top = topframes = ""; frames = inout = instack = 0; next }
    /^Output:/ { inout = 1; next }
    /^<end of output>/ { inout = 0; next }
    !inout { if (/^Test Failed/) report(); next }
    summary == "" && /^SUMMARY: (Address|Leak|UndefinedBehavior)Sanitizer/ { summary = $0 }
    summary == "" && / runtime error: / { summary = $0 }
    summary == "" && /LeakSanitizer has encountered a fatal error/ { summary = $0 }
    # A test that fails without a sanitizer report: its first assertion.
    failure == "" && /: Failure$/ { failure = $0 }
    # The first report'"'"'s stack: its first frames outside the sanitizer runtime and the allocator.
    top == "" && /ERROR: (Address|Leak)Sanitizer| runtime error: /  { instack = 1 }
    instack && /^ *#[0-9]+ 0x/ {
        if ($0 ~ /libsanitizer|libasan|libubsan|__interceptor_|in (malloc|calloc|realloc|operator new|operator delete)|\/usr\/include\/c\+\+\//) next
        frame = $0
        sub(/^ *#[0-9]+ 0x[0-9a-f]+ +(in )?/, "", frame)
        sub(/ \(BuildId: [0-9a-f]+\)/, "", frame)
        gsub(/std::__cxx11::basic_string<char, std::char_traits<char>, std::allocator<char> >/, "std::string", frame)
        topframes = topframes (frames ? "\n         " : "") substr(frame, 1, 200)
        if (++frames == 3) { top = topframes; instack = 0 }
        next
    }
    instack && frames > 0 && !/^ *#[0-9]+ / { top = topframes; instack = 0 }
    function report() {
        failed++
        printf "FAILED %s\n    %s\n    top: %s\n", name,
            (summary != "" ? summary : failure != "" ? "no sanitizer report; " failure : "no sanitizer report, no assertion failed (see the log)"),
            (top == "" ? (topframes == "" ? "-" : topframes) : top)
    }
    END { if (!failed) print "no failed test" }
' "$log"
exit "$status"
