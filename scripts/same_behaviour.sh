#!/usr/bin/env bash
# Shows that two builds of omniguide behave the same, bit for bit: a restructuring must not
# change what the robot does. For each world (default: the campus loop and the obstacle
# course, seed 1) both binaries run `omniguide demo` (map.json, both summaries, the figures),
# then `omniguide guide --trace` on the demo's map (the per-cycle CSV; with TEACH_TRACE=1 also
# `omniguide learn --trace`). Everything must be byte-identical except the summaries'
# wall-clock fields.
#
#   scripts/same_behaviour.sh OMNIGUIDE_BEFORE OMNIGUIDE_AFTER [OUT_DIR] [WORLD.yaml ...]
#   scripts/same_behaviour.sh --ref COMMIT [OUT_DIR] [WORLD.yaml ...]
#
# --ref builds COMMIT's omniguide in a temporary git worktree (ccache makes it quick when the
# objects were built before) and compares it with build/release/omniguide of this checkout.
# The two binaries run side by side, one render thread each. Exit 0: identical; 1: a
# difference (listed); 2: bad usage.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)

usage() {
  sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}
[ $# -ge 1 ] || usage
case "$1" in -h | --help) usage ;; esac

if [ "$1" = "--ref" ]; then
  [ $# -ge 2 ] || usage
  ref=$2
  shift 2
  worktree=$(mktemp -d /tmp/omniguide-ref.XXXXXX)
  trap 'git -C "$root" worktree remove --force "$worktree" >/dev/null 2>&1 || true' EXIT
  git worktree add --detach "$worktree" "$ref" >/dev/null
  echo "same_behaviour: building $ref in $worktree" >&2
  (cd "$worktree" &&
    cmake --preset release -G Ninja -DOMNIGUIDE_ROS=OFF -DOMNIGUIDE_BUILD_TESTS=OFF \
      -DOMNIGUIDE_BUILD_BENCHMARKS=OFF >/dev/null &&
    cmake --build --preset release --target omniguide_cli >/dev/null)
  before="$worktree/build/release/omniguide"
  after="$root/build/release/omniguide"
else
  [ $# -ge 2 ] || usage
  before=$(realpath "$1")
  after=$(realpath "$2")
  shift 2
fi
for binary in "$before" "$after"; do
  [ -x "$binary" ] || { echo "same_behaviour: not an executable: $binary" >&2; exit 2; }
done
out=${1:-$(mktemp -d /tmp/omniguide-same.XXXXXX)}
[ $# -ge 1 ] && shift
worlds=("$@")
[ ${#worlds[@]} -gt 0 ] || worlds=(config/worlds/campus_loop.yaml config/worlds/obstacles.yaml)
seed=1

# One binary's runs of every world, into $out/$2.
run_all() {
  local binary=$1 side=$2 world name dir
  for world in "${worlds[@]}"; do
    name=$(basename "$world" .yaml)
    dir="$out/$side/$name"
    rm -rf "$dir"
    mkdir -p "$dir"
    "$binary" demo --world "$world" --out "$dir/demo" --seed "$seed" --threads 1 \
      >"$dir/demo.out" 2>"$dir/demo.err"
    if [ "${TEACH_TRACE:-0}" = 1 ]; then
      "$binary" learn --world "$world" --seed "$seed" --out "$dir/learn_map.json" \
        --trace "$dir/teach_trace.csv" --threads 1 >/dev/null 2>&1
    fi
    "$binary" guide --world "$world" --map "$dir/demo/map.json" --trace "$dir/guide_trace.csv" \
      --threads 1 >/dev/null 2>&1
  done
}

echo "same_behaviour: ${worlds[*]} (seed $seed) with $before and $after, into $out" >&2
run_all "$before" before &
pid=$!
run_all "$after" after
wait "$pid"

python3 - "$out" <<'EOF'
import json, pathlib, sys

out = pathlib.Path(sys.argv[1])
# Wall-clock readings differ from run to run; everything else must not.
WALL = {"wall_s"}

def strip(value):
    if isinstance(value, dict):
        return {k: strip(v) for k, v in value.items() if k not in WALL}
    if isinstance(value, list):
        return [strip(v) for v in value]
    return value

before, after = out / "before", out / "after"
differences, compared = [], 0
for a in sorted(p for p in before.rglob("*") if p.is_file()):
    rel = a.relative_to(before)
    b = after / rel
    if rel.suffix in (".out", ".err"):
        continue  # progress and timings on the terminal
    compared += 1
    if not b.exists():
        differences.append(f"{rel}: missing after")
    elif rel.suffix == ".json" and rel.name != "map.json" and rel.name != "learn_map.json":
        # Summaries name the files they wrote: the two runs' folders differ.
        text_a = a.read_text().replace(str(before), "OUT")
        text_b = b.read_text().replace(str(after), "OUT")
        if strip(json.loads(text_a)) != strip(json.loads(text_b)):
            differences.append(f"{rel}: differs (beyond wall-clock fields)")
    elif rel.name == "report.html":
        continue  # embeds the summaries, wall times included
    elif a.read_bytes() != b.read_bytes():
        differences.append(f"{rel}: differs")
for b in sorted(p for p in after.rglob("*") if p.is_file()):
    if not (before / b.relative_to(after)).exists():
        differences.append(f"{b.relative_to(after)}: new after")
for line in differences:
    print("DIFFERENT " + line)
print(f"same_behaviour: {compared} files compared, {len(differences)} different")
sys.exit(1 if differences else 0)
EOF
