#!/usr/bin/env bash
# Fails (exit 1) when a C++ file of the project differs from what clang-format makes of it, and
# names the files; `bash scripts/check_format.sh --fix` formats them in place. The version is
# pinned (clang-format-14, Debian 12's, installed by scripts/setup.sh): another version lays out
# some lines differently, and the check must not depend on which one a machine has.
# The files: every tracked *.cpp and *.h (git ls-files), or, outside a git checkout, every one
# under apps/, bench/, examples/, fuzz/, glsl/, modules/, processors/ and tests/.
set -euo pipefail
cd "$(dirname "$0")/.."
tool=clang-format-14
if ! command -v "$tool" >/dev/null; then
    echo "check_format: $tool not found (bash scripts/setup.sh installs it)" >&2
    exit 2
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
    mapfile -t files < <(git ls-files -- '*.cpp' '*.h')
else
    mapfile -t files < <(find apps bench examples fuzz glsl modules processors tests \
        -name '*.cpp' -o -name '*.h' 2>/dev/null | sort)
fi
if [ "${1:-}" = --fix ]; then
    "$tool" -i "${files[@]}"
    echo "check_format: formatted ${#files[@]} files"
    exit 0
fi
# One run over every file: each difference is a "<file>:<line>:<col>: error: code should be
# clang-formatted" line.
status=0
report=$("$tool" --dry-run -Werror "${files[@]}" 2>&1) || status=$?
mapfile -t bad < <(printf '%s\n' "$report" |
    sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' | sort -u)
if [ "$status" -ne 0 ] && [ ${#bad[@]} -eq 0 ]; then
    printf '%s\n' "$report" | head -20
    echo "check_format: $tool failed (exit $status) without naming a file" >&2
    exit 2
fi
if [ ${#bad[@]} -gt 0 ]; then
    echo "check_format: ${#bad[@]} of ${#files[@]} files are not formatted ($tool, .clang-format):"
    printf '  %s\n' "${bad[@]}"
    echo "check_format: run 'bash scripts/check_format.sh --fix'"
    exit 1
fi
echo "check_format: all ${#files[@]} files formatted"
