#!/usr/bin/env bash
# Issue 13's latency through ROS on this machine: frame stamp → cmd_vel publish, p50 and p95,
# with the shipped camera's 1600×1200 frames at 5 Hz. The integration run (teach and guide
# straight_short) on the wall clock: omniguide_sim_ros stamps each frame as it publishes it
# (after rendering: a camera's stamp is its exposure, the simulator's rendering is not the
# pipeline's), and omniguide_ros reports, per cycle, the wall time from that stamp to the
# command it then publishes (its summary's latency_ms_p50 / _p95). A measurement, not a test.
#
#   ros/tests/latency.sh [OMNIGUIDE_ROS OMNIGUIDE_SIM_ROS]   (default: build/release/ros/…)
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
node="${1:-$root/build/release/ros/omniguide_ros}"
sim="${2:-$root/build/release/ros/omniguide_sim_ros}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
CLOCK=wall RECORD=0 FAULTS=0 bash "$root/ros/tests/integration.sh" "$node" "$sim" \
  "$root/build/release/omniguide" "$root" "$out" | grep -i "latency\|completed"
