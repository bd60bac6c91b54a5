#!/usr/bin/env bash
# Quick start, step 1: install what is missing, build (release), run the main job: the demo on
# the campus loop — teach the route on the built-in simulator (curb following, a hand-guided
# stretch, two corners; about 100 m), plan it, then guide a person along the map just made
# (another noise seed), writing the map, both summaries and the figures under build/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release -G Ninja >/dev/null
# Only the command-line tool: the tests, benchmarks, fuzzers and the ROS adapter are
# scripts/test.sh's to build.
cmake --build --preset release --target omniguide_cli
./build/release/omniguide demo --world config/worlds/campus_loop.yaml --out build/demo
