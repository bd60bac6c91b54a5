#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build (release), run the main job: teach the
# campus loop on the built-in simulator (curb following, a hand-guided stretch, two corners;
# about 100 m), writing build/campus_map.json and the map figures under build/campus_figures/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release -G Ninja >/dev/null
cmake --build --preset release
./build/release/omniguide learn --world config/worlds/campus_loop.yaml \
  --out build/campus_map.json --figures build/campus_figures
