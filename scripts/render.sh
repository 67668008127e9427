#!/usr/bin/env bash
# The main job: installs what is missing, builds, and renders the scene workspaces into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
mkdir -p out
shopt -s nullglob
workspaces=(workspaces/*.json workspaces/examples/*.json)
for ws in "${workspaces[@]}"; do
    echo "== strata run $ws"
    ./build/apps/strata run "$ws" --output out --stats "out/$(basename "$ws" .json).stats.json"
done
echo "Images are in out/"
