#!/usr/bin/env bash
# Installs the build tree into a temporary prefix and checks what a user of the package gets:
#  - a program of its own (consumer/) configures with find_package(Strata), links
#    Strata::hybrid, and renders a shipped workspace from the installed share folder;
#  - the installed `strata` finds its shaders and data under the prefix, not in the source tree,
#    renders a workspace, and still does after the prefix is moved elsewhere;
#  - the installed Python module imports from the prefix alone, renders the heart and the protein,
#    and slices a numpy volume with the example plugin built against the prefix, moved too;
#  - the example plugin module builds against the prefix and loads into the installed strata,
#    moved too.
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
source=$(cd "$2" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix

cmake --install "$build" --prefix "$prefix" > "$work/install.log"
for f in bin/strata lib/cmake/Strata/StrataConfig.cmake lib/cmake/Strata/StrataTargets.cmake \
         include/strata/core/network.h include/strata/render/abuffer.h \
         include/strata/processors/rendering/fragment_collector.h include/strata/glsl/util/bindings.h \
         share/strata/glsl/abuffer/resolve.comp share/strata/glsl/abuffer/layouts/paged_list.glsl \
         share/strata/workspaces/heart.json; do
    [ -e "$prefix/$f" ] || { echo "not installed: $f"; exit 1; }
done

# The package, from a program of its own.
cmake -S "$source/tests/install/consumer" -B "$work/consumer" -G Ninja \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer.log" 2>&1 ||
    { cat "$work/consumer.log"; exit 1; }
cmake --build "$work/consumer" >> "$work/consumer.log" 2>&1 || { cat "$work/consumer.log"; exit 1; }
out=$(cd "$work" && "$work/consumer/consumer" "$prefix/share/strata/workspaces/heart.json")
echo "$out"
grep -q "^image 64x48 mean 0\.[0-9]*[1-9]" <<< "$out" || { echo "consumer image is black"; exit 1; }
grep -q "^layouts: linkedList pagedList layered counted" <<< "$out"

# The installed command: its paths, then a render, from a folder outside both trees.
check_paths() {  # $1: the prefix the paths must lie in
    local json
    (cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA "$1/bin/strata" info --json) \
        > "$work/info.json"
    python3 - "$1" "$source" "$work/info.json" <<'PY'
import json, sys
prefix, source, info = sys.argv[1], sys.argv[2], sys.argv[3]
paths = json.load(open(info))["paths"]
assert paths["installed"], paths
for key in ("shaders", "data", "workspaces"):
    assert paths[key].startswith(prefix + "/share/strata/"), (key, paths[key])
for directory in paths["shaderSearchPath"]:
    assert not directory.startswith(source), ("source tree on the shader path", directory)
PY
}
check_paths "$prefix"
mkdir "$work/out"
(cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA "$prefix/bin/strata" run \
    "$prefix/share/strata/workspaces/heart.json" --output "$work/out" --size 64x48 > /dev/null)
ls "$work/out"/*.png > /dev/null

# --- The installed Python module ---------------------------------------------------------------
# Imported from the prefix alone (PYTHONPATH names only the installed package folder, the working
# folder is outside both trees): it must come from the prefix, find its shaders and data there,
# and render a shipped workspace. $1: the prefix.
check_python() {
    local site plugin=$work/plugin-prefix/lib/strata/modules/volume_slice.so
    site=$(cd "$1" && ls -d lib/python3*/dist-packages | head -n 1)
    [ -n "$site" ] && [ -e "$1/$site/strata/__init__.pyi" ] || { echo "Python module not installed"; exit 1; }
    (cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA PYTHONPATH="$1/$site" \
        PYTHONDONTWRITEBYTECODE=1 /usr/bin/python3 - "$1" "$source" <<'PY'
import os, sys
prefix, source = sys.argv[1], sys.argv[2]
import strata
assert strata.__file__.startswith(prefix + "/"), strata.__file__
paths = strata.paths()
assert paths["installed"], paths
for key in ("glsl", "data", "workspaces"):
    assert paths[key].startswith(prefix + "/share/strata/"), (key, paths[key])
net = strata.load(os.path.join(paths["workspaces"], "heart.json"))
net["collect"].size = (48, 36)
net.run("compose")
image = net.output("compose.image")
assert image.shape == (36, 48) and image.color[..., :3].mean() > 0.01, "black heart"
print("installed Python module rendered the heart", image.shape)
# The protein scene.
protein = strata.load(os.path.join(paths["workspaces"], "protein.json"))
protein["collect"].size = (40, 40)
protein.run("compose")
assert protein.output("compose.image").color[..., :3].mean() > 0.01, "black protein"
print("installed Python module rendered the protein")
PY
    ) || { echo "installed Python module failed"; exit 1; }
    # A volume of one's own from numpy through a processor of one's own: the plugin tests of the
    # build tree, run on the installed module and the example plugin built against the prefix.
    (cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA PYTHONPATH="$1/$site" \
        PYTHONDONTWRITEBYTECODE=1 STRATA_TEST_PLUGIN="$plugin" /usr/bin/python3 -m pytest -q \
        -p no:cacheprovider "$source/tests/python/test_modules.py") ||
        { echo "installed Python module failed with the example plugin"; exit 1; }
}
# --- The example plugin module (examples/plugin) ----------------------------------------------
# Built against the installed package alone, then checked with the installed strata
# (tests/modules/check_example_plugin.sh: `info` lists its processor with the module's name by
# --module and by STRATA_MODULE_PATH, `run --module` renders its workspace, volume_slice_check
# compares the slices with closed-form answers and the run's GPU image with the CPU
# reference); installed into a prefix of its own, it loads from a folder on STRATA_MODULE_PATH.
# $1: the Strata prefix.
build_plugin() {
    cmake -S "$source/examples/plugin" -B "$work/plugin" -G Ninja -DCMAKE_BUILD_TYPE=Release \
          -DCMAKE_PREFIX_PATH="$1" -DCMAKE_INSTALL_PREFIX="$work/plugin-prefix" \
          > "$work/plugin.log" 2>&1 &&
        cmake --build "$work/plugin" >> "$work/plugin.log" 2>&1 &&
        cmake --install "$work/plugin" >> "$work/plugin.log" 2>&1 ||
        { cat "$work/plugin.log"; echo "example plugin did not build against $1"; exit 1; }
    (cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA bash \
        "$source/tests/modules/check_example_plugin.sh" "$1/bin/strata" \
        "$work/plugin/modules/volume_slice.so" "$work/plugin/volume_slice_check" \
        "$source/examples/plugin/workspaces/head_slice.json") ||
        { echo "example plugin check failed"; exit 1; }
}
# The installed module with a (moved) strata: from its folder on STRATA_MODULE_PATH, beside the
# built-in processors. $1: the Strata prefix.
run_installed_plugin() {
    local modules=$work/plugin-prefix/lib/strata/modules out=$work/plugin-out
    [ -e "$modules/volume_slice.so" ] && [ -e "$modules/glsl/volume_slice/slice.comp" ] ||
        { echo "example plugin not installed with its shaders"; exit 1; }
    rm -rf "$out" && mkdir "$out"
    (cd "$work" && env -u STRATA_GLSL_DIR -u STRATA_PROJECT_DATA STRATA_MODULE_PATH="$modules" \
        "$1/bin/strata" run "$work/plugin-prefix/share/volume_slice/workspaces/head_slice.json" \
        --output "$out" > /dev/null) || { echo "installed example plugin did not run"; exit 1; }
    ls "$out/head_slice.png" "$out/head_slice_exr.exr" > /dev/null
}
build_plugin "$prefix"
run_installed_plugin "$prefix"
if [ -e "$build/python/strata/__init__.py" ]; then
    check_python "$prefix"
fi

# Relocatable: the same files under another prefix.
mv "$prefix" "$work/moved"
check_paths "$work/moved"
if [ -e "$build/python/strata/__init__.py" ]; then
    check_python "$work/moved"
fi
run_installed_plugin "$work/moved"
echo "install test passed"
