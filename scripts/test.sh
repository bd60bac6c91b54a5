#!/usr/bin/env bash
# Quick start, step 2 (and what CI runs): install what is missing, check formatting, build and
# run the whole test suite twice: optimised, and under AddressSanitizer + UBSan.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

echo "== clang-format check"
mapfile -t sources < <(git ls-files '*.cc' '*.h' 2>/dev/null || find src include bench -name '*.cc' -o -name '*.h')
clang-format --dry-run -Werror "${sources[@]}"

jobs=$(nproc 2>/dev/null || echo 2)
configure() {
  # The ROS 1 adapter is required here (install-deps.sh installed it): a ROS that went
  # missing fails the run instead of leaving its tests out.
  cmake --preset "$1" -G Ninja -DOMNIGUIDE_ROS=ON >/dev/null
}

echo "== release: build"
configure release
cmake --build --preset release -j "$jobs"
echo "== release: test (all but the ROS integration test)"
ctest --preset release -j "$jobs" -E '^ros_integration$'

# The ROS integration test runs beside the sanitizer build: in lockstep its simulator and
# mission node take turns, so it keeps one core busy at most, and its results are exact in
# cycles however loaded the machine is.
echo "== release: ROS integration test, beside the asan build"
ros_log=$(mktemp)
trap 'rm -f "$ros_log"' EXIT
ctest --preset release -R '^ros_integration$' >"$ros_log" 2>&1 &
ros_pid=$!
echo "== asan: build"
configure asan
build_status=0
cmake --build --preset asan -j "$jobs" || build_status=$?
ros_status=0
wait "$ros_pid" || ros_status=$?
echo "== release: ROS integration test (run beside the asan build)"
cat "$ros_log"
if [ "$ros_status" -ne 0 ] || [ "$build_status" -ne 0 ]; then exit 1; fi
echo "== asan: test"
ctest --preset asan -j "$jobs"
