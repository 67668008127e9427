#!/usr/bin/env bash
# The example plugin module (examples/plugin) as a user meets it, with a given strata (the build
# tree's or an installed one) and a given build of the module:
#  - `strata info` lists its processor with the module's name, loaded by --module and from a
#    folder on STRATA_MODULE_PATH;
#  - `strata run --module` renders its workspace beside built-in processors;
#  - volume_slice_check compares the module's slices with closed-form answers, and the GPU image
#    the run wrote with the module's CPU reference.
# Usage: check_example_plugin.sh STRATA MODULE.so CHECK WORKSPACE
set -euo pipefail
strata=$1
module=$2
check=$3
workspace=$4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

info=$(cd "$work" && env -u STRATA_MODULE_PATH "$strata" info --module "$module")
grep -q "^  VolumeSlice (Volume, module volume_slice)$" <<< "$info" ||
    { echo "strata info --module does not list VolumeSlice of module volume_slice"; exit 1; }
grep -q "^  volume_slice  .*volume_slice\.so (1 processor)$" <<< "$info" ||
    { echo "strata info --module does not list the module volume_slice"; exit 1; }
json=$(cd "$work" && STRATA_MODULE_PATH=$(dirname "$module") "$strata" info --json)
python3 - "$json" <<'PY'
import json, sys
info = json.loads(sys.argv[1])
modules = {m["name"]: m for m in info["modules"]}
assert "volume_slice" in modules, modules.keys()
assert modules["volume_slice"]["processors"] == ["VolumeSlice"], modules["volume_slice"]
types = {p["type"]: p["module"] for p in info["processors"]}
assert types["VolumeSlice"] == "volume_slice" and types["VolumeSource"] == "hybrid", types
PY

mkdir "$work/out"
(cd "$work" && env -u STRATA_MODULE_PATH "$strata" run "$workspace" --module "$module" \
    --output "$work/out")
ls "$work/out/head_slice.png" "$work/out/head_slice_exr.exr" > /dev/null

"$check" "$module"
"$check" "$module" "$workspace" slice "$work/out/head_slice_exr.exr"
echo "example plugin check passed"
