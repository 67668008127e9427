#!/usr/bin/env bash
# Installs the Debian 12 packages Strata needs to build, run and test. Idempotent: installs only
# what is missing, and says what it installs.
set -euo pipefail

packages=(
    cmake ninja-build g++ pkg-config ccache git
    libglm-dev libepoxy-dev libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0 libglfw3-dev
    libpng-dev libopenexr-dev openexr libopenimageio-dev openimageio-tools fonts-dejavu-core libfreetype-dev
    libvtk9-dev ffmpeg
    libopenmpi-dev openmpi-bin
    nlohmann-json3-dev libcli11-dev libtbb-dev
    libgtest-dev libgmock-dev libbenchmark-dev
    xvfb xauth mesa-utils
    # The Python module (modules/python) and its tests; matplotlib for docs/python.md's example.
    # tqdm: the progress bar of a long net.run() in a terminal.
    python3-dev pybind11-dev python3-pybind11 python3-numpy python3-pytest python3-matplotlib
    python3-tqdm
    # mypy (and its stubtest): tests/python/test_stubs.py checks the type stubs.
    mypy
    # A Jupyter kernel and nbclient: tests/python/test_notebooks.py runs examples/notebooks/;
    # the notebook server: tests/python/test_live_view.py shows a live view in a notebook.
    python3-nbclient python3-ipykernel python3-nbformat jupyter-notebook
    # The node editor (strata edit): its HTTP library, and a real browser for its tests.
    libcpp-httplib-dev chromium chromium-driver python3-selenium
    # scripts/fuzz.sh: clang and its runtimes (libFuzzer, ASan, UBSan for clang).
    clang libclang-rt-14-dev
    # scripts/check_format.sh (a ctest test): the formatter, at a pinned version.
    clang-format-14
)

missing=()
for p in "${packages[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$p")
    fi
done

if [ ${#missing[@]} -eq 0 ]; then
    echo "setup: all ${#packages[@]} packages already installed"
    exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
