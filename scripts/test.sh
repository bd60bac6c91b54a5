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
for preset in release asan; do
  echo "== ${preset}: build"
  # The ROS 1 adapter is required here (install-deps.sh installed it): a ROS that went
  # missing fails the run instead of leaving its tests out.
  cmake --preset "$preset" -G Ninja -DOMNIGUIDE_ROS=ON >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  echo "== ${preset}: test"
  ctest --preset "$preset" -j "$jobs"
done
