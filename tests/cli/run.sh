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

check() {  # check NAME EXPECTED_CODE COMMAND...
  local name=$1 expected=$2
  shift 2
  "$@" >"$work/out" 2>"$work/err" </dev/null
  local code=$?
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
check "perceive bad method" 2 "$cli" perceive --world "$world" --method sgbm
expect_in "perceive bad method message" "$work/err" "radial or window"

echo "cli: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
