#!/usr/bin/env bash
# Frames per second of `strata view` while the camera orbits (issue 7): plays a script of 20
# orbit steps of 3 degrees with the camera marked as moving, in a window under Xvfb, and prints
# the median frame time of those steps. A viewer frame is the wall time of the network run:
# capture, resolve and the read-back of the image the window displays.
#
#   bench/viewer_fps.sh WORKSPACE [WxH] [efd]
#
# With `efd` the script first presses E (early fragment discarding on).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
workspace="${1:?usage: bench/viewer_fps.sh WORKSPACE [WxH] [efd]}"
size="${2:-400x400}"
strata="${STRATA:-$here/build/apps/strata}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
{
    printf '['
    if [ "${3:-}" = efd ]; then printf '{"key": "e"}, '; fi
    printf '{"moving": true}'
    for _ in $(seq 20); do printf ', {"orbit": [3, 0]}'; done
    printf ', {"moving": false}]\n'
} >"$work/steps.json"
xvfb-run -a -s "-screen 0 1280x1024x24" \
    "$strata" view "$workspace" --size "$size" --script "$work/steps.json" >"$work/log"
grep -o '^frame [0-9.]* ms' "$work/log" | awk '{print $2}' | sort -n |
    awk -v ws="$workspace" -v size="$size" -v efd="${3:-}" '
    { t[NR] = $1 }
    END {
        if (NR == 0) { print "viewer_fps: no frame times in the viewer output" > "/dev/stderr"; exit 1 }
        m = (NR % 2) ? t[(NR + 1) / 2] : (t[NR / 2] + t[NR / 2 + 1]) / 2
        printf "%s at %s%s: %d orbit frames, median %.1f ms = %.2f fps (min %.1f, max %.1f ms)\n",
               ws, size, efd == "efd" ? " with early discarding" : "", NR, m, 1000 / m, t[1], t[NR]
    }'
