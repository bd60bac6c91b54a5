#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build (release), run the main job.
# Until the teach phase exists, the main job is the design of the thesis camera, printed as a
# table, and the ground coverage of the shipped camera mount (build/coverage.png).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release -G Ninja >/dev/null
cmake --build --preset release
./build/release/omniguide design
./build/release/omniguide coverage --camera config/thesis_camera.yaml --out build/coverage.png
