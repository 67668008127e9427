#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite (unit and OpenGL tests on
# Mesa's llvmpipe through EGL).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir build --output-on-failure --timeout 600 -j "$(nproc)"
