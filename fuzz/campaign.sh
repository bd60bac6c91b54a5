#!/usr/bin/env bash
# A long fuzzing campaign (issue 14: ≥ 30 min per harness), one harness after another:
#   fuzz/campaign.sh BUILD_DIR WORK_DIR [SECONDS_PER_HARNESS=1800] [HARNESS...]
# BUILD_DIR is a Clang sanitizer build (the asan preset: build/asan). Each harness keeps its
# corpus in WORK_DIR/NAME/corpus across runs (seeded from the shipped files and the regression
# inputs, which are never written to) and its crashes in WORK_DIR/NAME/; the last line per
# harness is its figures: executions, coverage (edges), corpus size, crashes. A crash found
# belongs in fuzz/regressions/NAME/ with a unit test, once fixed.
set -euo pipefail
build=$1 work=$2 seconds=${3:-1800}
shift $(( $# >= 3 ? 3 : $# ))
src=$(cd "$(dirname "$0")/.." && pwd)
harnesses=("$@")
[[ ${#harnesses[@]} -gt 0 ]] || harnesses=(world camera calibration map odometer image ros_messages)
declare -A seeds=([world]=config/worlds [camera]=config [calibration]=fuzz/seeds/calibration
                  [map]=fuzz/seeds/map [odometer]=data/thesis [image]=fuzz/seeds/image
                  [ros_messages]=)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
for name in "${harnesses[@]}"; do
  binary=$build/fuzz_$name
  [[ -x $binary ]] || binary=$build/ros/fuzz_$name
  [[ -x $binary ]] || { echo "campaign: no fuzz_$name in $build" >&2; exit 2; }
  dir=$work/$name
  mkdir -p "$dir/corpus"
  inputs=("$dir/corpus")
  [[ -n "${seeds[$name]}" ]] && inputs+=("$src/${seeds[$name]}")
  inputs+=("$src/fuzz/regressions/$name")
  echo "campaign: $name for $seconds s" >&2
  set +e
  "$binary" -max_total_time="$seconds" -rss_limit_mb=4096 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$dir/" "${inputs[@]}" > "$dir/log.txt" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$dir/log.txt" | tail -1 | awk '{print $2}')
  cov=$(grep -oE 'cov: [0-9]+' "$dir/log.txt" | tail -1 | awk '{print $2}')
  corpus=$(find "$dir/corpus" -type f | wc -l)
  crashes=$(find "$dir" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'leak-*' -o -maxdepth 1 -name 'timeout-*' -o -maxdepth 1 -name 'oom-*' | wc -l)
  echo "$name: exit $rc, ${execs:-0} executions, ${cov:-0} edges, $corpus corpus inputs, $crashes crashes"
done
