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
