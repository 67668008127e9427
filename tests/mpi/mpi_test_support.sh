# Shared by the MPI test scripts (sourced; they define fail()).

# stop_rank_one FILE PATTERN: waits (up to 30 s) until FILE exists, then stops (SIGSTOP) the
# process whose command line matches PATTERN and whose environment says it is MPI rank 1, so
# that the job's other ranks must notice the silence; sets `stopped` to its pid (for the
# kill -CONT afterwards), and fails when there is no such process.
stop_rank_one() {
    local file=$1 pattern=$2 pid
    stopped=""
    for _ in $(seq 1 3000); do
        [ -e "$file" ] && break
        sleep 0.01
    done
    for pid in $(pgrep -f -- "$pattern" || true); do
        if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx "OMPI_COMM_WORLD_RANK=1"; then
            kill -STOP "$pid" && stopped=$pid
        fi
    done
    [ -n "$stopped" ]
}

# Under AddressSanitizer (scripts/sanitize.sh sets ASAN_OPTIONS) the ranks run without
# LeakSanitizer, still under AddressSanitizer and UndefinedBehaviorSanitizer. Open MPI 4.1 and
# PMIx leave about 121 KB in about 3350 blocks allocated at exit on every rank (MPI_Finalize does
# not free them), and they unload their components' code before LeakSanitizer looks, so the
# reports name no module that a suppression could match ("<unknown module>"; keeping the
# components loaded with OMPI_MCA_mca_base_component_disable_dlclose=1 and
# PMIX_MCA_mca_base_component_disable_dlclose=1 did not change that). Strata's own data-parallel
# code stays leak-checked: MpiData.clipbox runs --distribute data in one process without
# mpirun, and tests/unit/test_bricks.cpp the split and the compositing.
rank_options=()
if [ -n "${ASAN_OPTIONS:-}" ]; then
    rank_options=(-x "ASAN_OPTIONS=${ASAN_OPTIONS}:detect_leaks=0")
fi
mpi+=("${rank_options[@]}")
