#!/usr/bin/env bash
# Issue 11's avoidance acceptance on the simulator: for each seed, teach the route of a world
# whose obstacles appear only in the guide phase (config/worlds/obstacles.yaml: every scenario
# along one route), guide a person back along it, and tabulate each scenario from the truth:
# the robot's and the person's closest approach, and the distance after passing until the
# robot is back within 5 cm of the taught path.
#
#   scripts/obstacle_acceptance.sh [OUT_DIR]     (default obstacle_acceptance/)
#
# Environment: OMNIGUIDE (the binary, default build/release/omniguide), WORLD (default
# config/worlds/obstacles.yaml), SEEDS (default "1 2 3 4 5"), JOBS (parallel runs, default 2).
# Writes OUT_DIR/seedN/ (each demo's map, summaries and figures), OUT_DIR/seedN.txt (its
# summary) and OUT_DIR/table.md; exits 1 if a run did not arrive or touched anything.
set -euo pipefail

if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${OMNIGUIDE:-$root/build/release/omniguide}"
world="${WORLD:-$root/config/worlds/obstacles.yaml}"
seeds="${SEEDS:-1 2 3 4 5}"
jobs="${JOBS:-2}"
out="${1:-obstacle_acceptance}"
if [[ ! -x "$bin" ]]; then
  echo "obstacle_acceptance: no omniguide binary at $bin (build first, or set OMNIGUIDE)" >&2
  exit 2
fi
if [[ ! -f "$world" ]]; then
  echo "obstacle_acceptance: no world file $world" >&2
  exit 2
fi
mkdir -p "$out"

start=$(date +%s)
running=0
for seed in $seeds; do
  echo "obstacle_acceptance: seed $seed: teach and guide on $(basename "$world")" >&2
  ("$bin" demo --world "$world" --out "$out/seed$seed" --seed "$seed" --threads 1 \
     >"$out/seed$seed.txt" 2>"$out/seed$seed.log" || true) &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n
    running=$((running - 1))
  fi
done
wait
echo "obstacle_acceptance: all runs done in $(($(date +%s) - start)) s" >&2

# The table: one row per obstacle and pedestrian, one column per seed with
# "robot / person clearance, back within 5 cm after"; then a row per run-wide figure.
table="$out/table.md"
{
  echo "# Obstacle acceptance: $(basename "$world"), seeds $seeds"
  echo
  echo "Each cell: robot clearance / person clearance (m, from the truth; 0 = contact);"
  echo "after the obstacle, the distance driven until back within 5 cm of the taught path."
  echo
  header="| scenario |"
  rule="|---|"
  for seed in $seeds; do
    header="$header seed $seed |"
    rule="$rule---|"
  done
  echo "$header"
  echo "$rule"
  first=$(echo "$seeds" | awk '{print $1}')
  grep -E '^  (obstacle|pedestrian) ' "$out/seed$first.txt" | sed -E 's/:.*//; s/^  //' |
    while read -r name; do
      row="| $name |"
      for seed in $seeds; do
        line=$(grep -F "  $name:" "$out/seed$seed.txt" || true)
        robot=$(echo "$line" | sed -nE 's/.*: robot ([^,]*), .*/\1/p')
        person=$(echo "$line" | sed -nE 's/.*, person (.*) clear.*/\1/p')
        back=$(echo "$line" | sed -nE 's/.*back within 5 cm (.*) after passing.*/\1/p')
        cell="$robot / $person"
        [[ -n "$back" ]] && cell="$cell, back $back"
        [[ -z "$line" ]] && cell=""
        row="$row ${cell:-?} |"
      done
      echo "$row"
    done
  for what in "arrived" "left the sidewalk" "person off the sidewalk" "obstacles:" \
              "blocking on empty frames" "blocking on mat frames"; do
    row="| $what |"
    for seed in $seeds; do
      case "$what" in
        arrived) cell=$(grep -E '^(arrived|NOT arrived)' "$out/seed$seed.txt" | sed -E 's/: [0-9.]+ m in / in /; s/ simulated.*//') ;;
        "left the sidewalk") cell=$(grep -o 'left the sidewalk: [a-z]*' "$out/seed$seed.txt" |
                                     tail -1 | sed 's/.*: //') ;;
        "person off the sidewalk") cell=$(grep -o 'person off the sidewalk: [a-z]*' \
                                           "$out/seed$seed.txt" | sed 's/.*: //') ;;
        "blocking on empty frames") cell=$(sed -nE \
            's/^detection: a blocking obstacle on ([0-9]+) of ([0-9]+) frames with nothing.*/\1 of \2/p' \
            "$out/seed$seed.txt") ;;
        "blocking on mat frames") cell=$(sed -nE \
            's/^detection: .*, on ([0-9]+) of ([0-9]+) with only a mat/\1 of \2/p' \
            "$out/seed$seed.txt") ;;
        *) cell=$(grep '^obstacles:' "$out/seed$seed.txt" | sed 's/^obstacles: //; s/;.*//') ;;
      esac
      row="$row ${cell:-?} |"
    done
    echo "$row"
  done
} >"$table"
cat "$table"

# Fail on a run that did not arrive, touched an obstacle or left the sidewalk.
status=0
for seed in $seeds; do
  if ! grep -q '^arrived' "$out/seed$seed.txt"; then
    echo "obstacle_acceptance: seed $seed did not arrive (see $out/seed$seed.log)" >&2
    status=1
  fi
  if grep -E '^  (obstacle|pedestrian) .*robot 0\.00 m' "$out/seed$seed.txt" >/dev/null; then
    echo "obstacle_acceptance: seed $seed: the robot touched an obstacle" >&2
    status=1
  fi
  if grep -E 'left the sidewalk: yes|person off the sidewalk: yes' "$out/seed$seed.txt" >/dev/null; then
    echo "obstacle_acceptance: seed $seed: off the sidewalk" >&2
    status=1
  fi
done
exit $status
