#!/usr/bin/env bash
# End-to-end checks of the real `omniguide` executable: exit codes, stdout vs stderr, files.
# Usage: run.sh path/to/omniguide path/to/repo
set -u
cli=$1
repo=$2
camera="$repo/config/thesis_camera.yaml"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
timings="$work/timings"  # seconds and name of each check, for the slowest list at the end

check() {  # check NAME EXPECTED_CODE COMMAND...
  local name=$1 expected=$2
  shift 2
  local start
  start=$(date +%s.%N)
  "$@" >"$work/out" 2>"$work/err" </dev/null
  local code=$?
  awk -v a="$start" -v b="$(date +%s.%N)" -v n="$name" 'BEGIN { printf "%.2f %s\n", b - a, n }' \
    >>"$timings"
  if [ "$code" -eq "$expected" ]; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $name: exit $code, expected $expected"
    sed 's/^/  stderr: /' "$work/err" | head -5
  fi
}

expect_in() {  # expect_in NAME FILE TEXT
  if grep -q -- "$3" "$2"; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: $1: '$3' not in $(basename "$2")"; fi
}

check "main job" 0 "$cli" design
expect_in "design table" "$work/out" "Mirror 1"
check "help" 0 "$cli" --help
check "verb help" 0 "$cli" project --help
check "unknown verb" 2 "$cli" fly
expect_in "unknown verb message" "$work/err" "unknown verb 'fly'"
check "unknown flag" 2 "$cli" design --colour red
check "missing camera" 2 "$cli" project --camera "$work/none.yaml"

printf 'X,Y,Z\n0,2,-0.8\n1,1,-0.5\n' >"$work/points.csv"
"$cli" project --camera "$camera" <"$work/points.csv" >"$work/pixels.csv" 2>"$work/err"
expect_in "project header" "$work/pixels.csv" "u1,v1,u2,v2"
"$cli" triangulate --camera "$camera" <"$work/pixels.csv" >"$work/xyz.csv" 2>"$work/err"
expect_in "triangulate back" "$work/xyz.csv" "^0.99999999\|^1.0000000\|^1,"

printf 'X,Y,Z\n1,2\n' >"$work/bad.csv"
"$cli" project --camera "$camera" <"$work/bad.csv" >"$work/out" 2>"$work/err"
code=$?
if [ $code -eq 2 ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: bad csv exit $code"; fi
expect_in "bad csv names the line" "$work/err" "stdin:2"

printf 'version: 1\nimage: {width: 1600, height: 1200}\nfocal_length_px: 2187.5\nprincipal_point: [799.5, 599.5]\nmirror1: {a: 0.0958, b: 0.1154}\nmirror2: {a: -1, b: 0.0438}\n' >"$work/cam.yaml"
check "negative a" 2 "$cli" coverage --camera "$work/cam.yaml"
expect_in "negative a message" "$work/err" "mirror2.a"

check "coverage picture" 0 "$cli" coverage --camera "$camera" --cell 0.1 --out "$work/cov.png"
if [ -s "$work/cov.png" ] && ! ls "$work"/.cov.png.tmp* >/dev/null 2>&1; then passed=$((passed + 1)); else
  failed=$((failed + 1)); echo "FAIL: coverage png not written atomically"; fi

# perceive: a simulator frame with the curb 1 m to the right, a hand on the UP region, and bad input.
world="$repo/config/worlds/campus_loop.yaml"
check "perceive json" 0 "$cli" perceive --world "$world" --pose 6,0,5 --json
expect_in "perceive found" "$work/out" '"found": true'
expect_in "perceive exposure" "$work/out" '"next_exposure"'
grep -v '^hands:\|^  - {at_distance' "$repo/config/worlds/straight_short.yaml" >"$work/hand_world.yaml"
printf 'hands:\n  - {start: 0.0, region: up, duration: 5.0}\n' >>"$work/hand_world.yaml"
check "perceive hand" 0 "$cli" perceive --world "$work/hand_world.yaml" --pose 0,0,0 --time 1 --json
expect_in "perceive hand up" "$work/out" '"command": "up"'
if [ -z "${OMNIGUIDE_SANITIZED:-}" ]; then  # each run renders a dozen frames
  check "perceive annotate" 0 "$cli" perceive --world "$world" --pose 6,0,5 --annotate "$work/p.png" \
    --thesis-windows "$repo/config/thesis_windows.yaml"
  if [ -s "$work/p.png" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: no annotated png"; fi
  "$cli" render --world "$world" --pose 6,0,5 --out "$work/frame.png" 2>/dev/null
  check "perceive image" 0 "$cli" perceive --image "$work/frame.png" --camera "$camera" --json
  expect_in "perceive image found" "$work/out" '"found": true'
fi
# perceive: obstacles ahead. The box in mid-sidewalk of obstacles.yaml appears only
# in the guide phase: 2.05 m ahead of the robot at x = 11.7, y -0.10 to +0.40, 0.8 m tall.
obstacles="$repo/config/worlds/obstacles.yaml"
if [ -z "${OMNIGUIDE_SANITIZED:-}" ]; then  # each renders a dozen frames; ObstacleDetectionTest runs there
  check "perceive obstacles teach" 0 "$cli" perceive --world "$obstacles" --pose 11.7,0,0 --json
  expect_in "perceive no obstacle while teaching" "$work/out" '"obstacles": \[\]'
  check "perceive obstacles guide" 0 "$cli" perceive --world "$obstacles" --pose 11.7,0,0 --phase guide --json
  expect_in "perceive obstacle blocking" "$work/out" '"blocking": true'
  expect_in "perceive obstacle distance" "$work/out" '"nearest_distance": 2.0'
fi
check "perceive bad phase" 2 "$cli" perceive --world "$obstacles" --pose 11.7,0,0 --phase later
expect_in "perceive bad phase message" "$work/err" "teach or guide"
printf 'P6\n8 6\n255\n' >"$work/small.ppm"; head -c 144 /dev/zero >>"$work/small.ppm"
check "perceive wrong size" 2 "$cli" perceive --image "$work/small.ppm" --camera "$camera"
expect_in "perceive wrong size message" "$work/err" "1600x1200"
check "perceive both sources" 2 "$cli" perceive --world "$world" --image "$work/small.ppm"
check "learn needs --out" 2 "$cli" learn --world "$world"
check "learn bad max time" 2 "$cli" learn --world "$world" --out "$work/m.json" --max-time -1
if [ ! -e "$work/m.json" ]; then passed=$((passed + 1)); else failed=$((failed + 1)); echo "FAIL: map written on bad input"; fi
if [ -z "${OMNIGUIDE_SANITIZED:-}" ]; then  # a whole 16 m lesson, ≈ 12 s in release
  check "learn straight_short" 0 "$cli" learn --world "$repo/config/worlds/straight_short.yaml" \
    --seed 3 --out "$work/m.json" --trace "$work/trace.csv" --figures "$work/figs" --json
  expect_in "learn completed" "$work/out" '"completed": true'
  expect_in "learn model-only error" "$work/out" '"node_error_max_model_only_m"'
  expect_in "learn map version" "$work/m.json" '"version": 1'
  expect_in "learn trace header" "$work/trace.csv" 'corrected_x,corrected_y'
  if [ -s "$work/figs/map_model_only.png" ]; then passed=$((passed + 1)); else
    failed=$((failed + 1)); echo "FAIL: no map_model_only.png"; fi
fi
# guide: bad maps are refused with the file, the field and the reason (exit 2).
ss="$repo/config/worlds/straight_short.yaml"
node() { echo "{\"type\": \"$1\", \"x\": $2, \"y\": 0, \"heading\": 0, \"guide_distance\": 1.0, \"curb_side\": \"right\", \"travelled\": $2}"; }
good_nodes="[$(node start 0), $(node end 16)]"
printf '{"version": 1, "set_distance": 1.0, "nodes": %s, "planned": %s}\n' "$good_nodes" "$good_nodes" >"$work/good.json"
check "guide needs --map" 2 "$cli" guide --world "$ss"
check "guide missing map" 2 "$cli" guide --world "$ss" --map "$work/none.json"
expect_in "guide missing map message" "$work/err" "none.json"
printf '{"version": 1, "set_distance": 1.0, "nodes": [' >"$work/broken.json"
check "guide truncated map" 2 "$cli" guide --world "$ss" --map "$work/broken.json"
expect_in "guide truncated map message" "$work/err" "not JSON"
sed 's/"version": 1/"version": 2/' "$work/good.json" >"$work/v2.json"
check "guide map version 2" 2 "$cli" guide --world "$ss" --map "$work/v2.json"
expect_in "guide map version message" "$work/err" "version"
printf '{"version": 1, "set_distance": 1.0, "nodes": %s, "planned": []}\n' "$good_nodes" >"$work/unplanned.json"
check "guide unplanned map" 2 "$cli" guide --world "$ss" --map "$work/unplanned.json"
expect_in "guide unplanned message" "$work/err" "no planned nodes"
sed 's/"x": 16/"x": 1e999/g' "$work/good.json" >"$work/inf.json"
check "guide non-finite node" 2 "$cli" guide --world "$ss" --map "$work/inf.json"
expect_in "guide non-finite message" "$work/err" "inf.json"
printf '{"version": 1, "set_distance": 1.0, "nodes": %s, "planned": [%s, %s, %s]}\n' "$good_nodes" \
  "$(node start 0)" "$(node inserted 9 | sed 's/"travelled": 9/"travelled": 20/')" "$(node end 16)" \
  >"$work/order.json"
check "guide nodes out of order" 2 "$cli" guide --world "$ss" --map "$work/order.json"
expect_in "guide order message" "$work/err" "goes backwards"
check "guide bad start offset" 2 "$cli" guide --world "$ss" --map "$work/good.json" --start-offset 0.1,x
# The soak's lap loop: two short laps in one process, a table of memory and time
# per cycle; under the sanitizers LeakSanitizer checks the process at exit.
check "guide laps" 1 "$cli" guide --world "$ss" --map "$work/good.json" --laps 2 --max-time 0.4 --json
expect_in "guide laps table" "$work/err" "heap in use"
expect_in "guide laps json" "$work/out" '"cycle_time_ratio"'
check "guide bad laps" 2 "$cli" guide --world "$ss" --map "$work/good.json" --laps 0
expect_in "guide bad laps message" "$work/err" "--laps must be 1-1000"
if [ -z "${OMNIGUIDE_SANITIZED:-}" ]; then  # guided runs on the map learn wrote above (≈ 8 s)
  check "guide straight_short" 0 "$cli" guide --world "$ss" --map "$work/m.json" --json \
    --figures "$work/gfigs" --trace "$work/gtrace.csv"
  expect_in "guide arrived" "$work/out" '"completed": true'
  expect_in "guide lateral key" "$work/out" '"lateral_error_rms_m"'
  expect_in "guide gap key" "$work/out" '"gap_middle_fraction"'
  expect_in "guide trace header" "$work/gtrace.csv" 'gap_m,region,command'
  for f in guide_path.png guide_gap.png guide_speed.png; do
    if [ -s "$work/gfigs/$f" ]; then passed=$((passed + 1)); else
      failed=$((failed + 1)); echo "FAIL: no $f"; fi
  done
  # Taught in another world, or with another camera: warned, named, still run (cut short).
  check "guide other world" 1 "$cli" guide --world "$repo/config/worlds/corner.yaml" \
    --map "$work/m.json" --max-time 1
  expect_in "guide other world warning" "$work/err" "was taught in"
  expect_in "guide other world names both" "$work/err" "corner.yaml"
  sed 's/^\(focal_length_px:\).*/\1 1400.0/' "$camera" >"$work/other_camera.yaml"
  if ! cmp -s "$camera" "$work/other_camera.yaml"; then
    check "guide other camera" 1 "$cli" guide --world "$ss" --map "$work/m.json" \
      --camera "$work/other_camera.yaml" --max-time 1
    expect_in "guide other camera warning" "$work/err" "another camera"
  fi
fi
check "perceive bad method" 2 "$cli" perceive --world "$world" --method sgbm
expect_in "perceive bad method message" "$work/err" "radial or window"

echo "cli: $passed passed, $failed failed; the slowest checks (s):"
sort -rn "$timings" | head -5 | awk '{printf "  %6.1f  %s\n", $1, substr($0, index($0, $2))}'
[ "$failed" -eq 0 ]
