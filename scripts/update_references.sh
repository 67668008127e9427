#!/usr/bin/env bash
# Remakes the regression references (tests/regression/) after an intended change of the
# images, and shows what changed: for every reference that changes, <name>.before.png,
# <name>.after.png and <name>.diff.png (black where equal) land in the folder given (default
# build/reference_changes). Review them, then commit the references with the change.
#   scripts/update_references.sh [FOLDER]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${STRATA_BUILD_DIR:-build}"
folder="${1:-$build/reference_changes}"
rm -rf "$folder"
mkdir -p "$folder"
folder="$(cd "$folder" && pwd)"
cmake --build "$build" --target strata_regression_tests strata_annotation_tests
STRATA_UPDATE_REFERENCES=1 STRATA_REFERENCE_DIFFS="$folder" \
    "$build/tests/regression/strata_regression_tests" | grep -E '^changed:' || true
# The colour legend's reference (tests/gl/reference/legend.png): git shows whether it changed.
STRATA_UPDATE_REFERENCES=1 "$build/tests/gl/strata_annotation_tests" \
    --gtest_filter=ColorLegendRender.MatchesTheReferenceAndTheMap > /dev/null
count=$(find "$folder" -name '*.diff.png' | wc -l)
echo "update_references: $count reference(s) changed; before/after/diff images in $folder"
git status --short tests/regression tests/gl/reference
