#!/usr/bin/env bash
# Issue 13's integration test: a ROS master on the loopback interface (on a free port), the
# simulator as a ROS robot (omniguide_sim_ros) and the missions on ROS topics (omniguide_ros):
# teach straight_short, then guide it back, in sim time. Fails if a process crashes, the
# master is not reachable, or a run misses the acceptance figures; cleans up every process it
# started.
#
#   ros/tests/integration.sh OMNIGUIDE_ROS OMNIGUIDE_SIM_ROS OMNIGUIDE SOURCE_DIR [OUT_DIR]
#
# The teach run is recorded with `rosbag record` (the camera topic and the node's ~inputs) and
# replayed with `omniguide replay`; the replayed map's nodes must equal the live map's. A third
# run guides again with faults injected through ROS (the camera topic silent for 2 s, odometry
# for 1 s, the sonar sending garbage for 1 s): each must stop the robot within one cycle of
# being seen, say why on ~state, and the run must go on and arrive when the data returns. In
# sim time the simulator runs in lockstep with the node (omniguide_sim_ros ~lockstep): sim
# time goes only as far as the node asks before each of its waits, after its command, so the
# fault reactions are exact in cycles whatever else loads the machine.
# Last, the simulator is killed mid-run (sim time): the node must give up within
# ~clock_timeout s, saying that /clock stopped.
#
# OUT_DIR (default: a temporary directory, removed afterwards) keeps the map, the summaries,
# the truth files and the logs. Environment: WORLD (default config/worlds/straight_short.yaml),
# SEED (default 1; the guide run uses SEED + 100, as `omniguide guide` does), CLOCK (sim, the
# default: sim time from /clock; wall: no /clock, every message stamped with the wall clock
# as it is sent, which is how ros/tests/latency.sh measures frame-to-command latency),
# MAX_TIME (default 150: s of sim time a mission may take before it gives up; straight_short
# takes 45 s to teach and 30 s to guide) and PHASE_TIMEOUT (default 2 × MAX_TIME + 30: s of
# wall time before a run's node is stopped, so a hang fails with the logs, not ctest's kill).
set -euo pipefail

if [[ $# -lt 4 ]]; then
  sed -n '2,28p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
node="$1"
sim="$2"
cli="$3"
src="$4"
keep="${5:-}"
world="${WORLD:-$src/config/worlds/straight_short.yaml}"
seed="${SEED:-1}"
clock="${CLOCK:-sim}"
max_time="${MAX_TIME:-150}"
phase_timeout="${PHASE_TIMEOUT:-$((2 * max_time + 30))}"
python=/usr/bin/python3
for tool in rosmaster rosparam /usr/lib/rosbag/record "$python" stdbuf timeout; do
  command -v "$tool" >/dev/null || { echo "integration: $tool not found" >&2; exit 1; }
done

if [[ -n "$keep" ]]; then
  work="$keep"
  mkdir -p "$work"
else
  work="$(mktemp -d)"
fi
pids=()
cleanup() {
  local status=$?
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  sleep 1
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [[ $status -ne 0 ]]; then
    echo "integration: FAILED; logs:" >&2
    for f in "$work"/*.log; do echo "---- $f" >&2; tail -n 25 "$f" >&2; done
    # What each mission said (its summary's log), where one was written.
    for f in "$work"/teach.json "$work"/guide.json "$work"/faults.json; do
      [[ -f "$f" ]] || continue
      echo "---- $f: the mission's log" >&2
      "$python" -c 'import json, sys; s = json.load(open(sys.argv[1]))
print("completed:", s.get("completed"), "reason:", s.get("reason"), "health:", s.get("health"))
print("\n".join(s.get("log", [])[-40:]))' "$f" >&2 || true
    done
  fi
  [[ -z "$keep" ]] && rm -rf "$work"
  exit $status
}
trap cleanup EXIT

port="$("$python" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
export ROS_HOME="$work/ros_home" ROS_LOG_DIR="$work/ros_log"
rosmaster --core -p "$port" >"$work/master.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  rosparam list >/dev/null 2>&1 && break
  sleep 0.1
done
rosparam list >/dev/null 2>&1 || { echo "integration: master on port $port not reachable" >&2; exit 1; }
if [[ "$clock" == wall ]]; then
  rosparam set /use_sim_time false
  clock_args=(_wall_stamps:=true)
else
  rosparam set /use_sim_time true
  clock_args=(_lockstep:=true _request_topic:=/omniguide/clock_request _rate:=0)
fi
echo "integration: master on 127.0.0.1:$port, $clock time" >&2

# One run: the simulator in the background, the node in the foreground until it ends. LABEL
# names its files; MODE is teach or guide.
run_phase() {
  local label="$1" phase="$2" phase_seed="$3"
  shift 3
  stdbuf -oL -eL "$sim" __name:=sim _world:="$world" _phase:="$phase" _seed:="$phase_seed" \
    _truth:="$work/${label}_truth.json" "${clock_args[@]}" "${sim_args[@]}" \
    >"$work/sim_$label.log" 2>&1 &
  local sim_pid=$!
  pids+=("$sim_pid")
  local start=$SECONDS
  local recorder_pid=""
  # (Command-line private parameters stay on the master: each phase sets its own.)
  local node_args=(_wait_for_recorder:=false)
  if [[ "$label" == faults ]]; then
    /usr/lib/rosbag/record -O "$work/faults_state.bag" /omniguide/state \
      >"$work/rosbag_record.log" 2>&1 &
    recorder_pid=$!
    pids+=("$recorder_pid")
    node_args=(_wait_for_recorder:=false)
    sleep 2  # the recorder subscribed before the run starts
  elif [[ "$label" == teach && "${RECORD:-1}" == 1 ]]; then
    # rosbag record, by the recorder it runs: Debian's `rosbag` wrapper (Python 3.11) dies in
    # its own SIGINT handler, though the recorder under it closes the bag. A big buffer: 5.8 MB
    # frames at 5 Hz must not be dropped.
    /usr/lib/rosbag/record --buffsize=2048 -O "$work/teach.bag" /camera/image_raw \
      /omniguide/inputs >"$work/rosbag_record.log" 2>&1 &
    recorder_pid=$!
    pids+=("$recorder_pid")
    node_args=(_wait_for_recorder:=true)
  fi
  local node_status=0
  # The node on a wall-clock leash: SIGINT ends a mission ("mission ended: stop requested"),
  # SIGKILL 15 s later a node that did not listen.
  timeout -s INT -k 15 "$phase_timeout" stdbuf -oL -eL "$node" __name:=omniguide \
    _mode:="$phase" _map:="$work/map.json" _summary:="$work/${label}.json" \
    _camera:="$src/config/thesis_camera.yaml" _max_time:="$max_time" "${node_args[@]}" "$@" \
    >"$work/node_$label.log" 2>&1 || node_status=$?
  if [[ $node_status -eq 124 || $node_status -eq 137 ]]; then
    echo "integration: omniguide_ros ($label) still running after $phase_timeout s wall:" \
      "stopped" >&2
    exit 1
  fi
  if [[ -n "$recorder_pid" ]]; then
    # The node's last inputs may still be on their way to the recorder (a loaded machine
    # delays it): stop it only once its bag has stopped growing for 2 s (at most 30 s).
    local active="$work/teach.bag.active" size=-1 quiet=0 waited=0
    while [[ -f "$active" && $quiet -lt 10 && $waited -lt 150 ]]; do
      local now_size
      now_size=$(stat -c %s "$active" 2>/dev/null || echo -1)
      if [[ "$now_size" == "$size" ]]; then quiet=$((quiet + 1)); else quiet=0; fi
      size=$now_size
      sleep 0.2
      waited=$((waited + 1))
    done
    kill -INT "$recorder_pid"
    wait "$recorder_pid" || true
    [[ "$label" != teach || -f "$work/teach.bag" ]] ||
      { echo "integration: rosbag record wrote no teach.bag" >&2; exit 1; }
  fi
  if ! kill -0 "$sim_pid" 2>/dev/null; then
    echo "integration: omniguide_sim_ros ($label) died" >&2
    exit 1
  fi
  kill -INT "$sim_pid"
  local sim_status=0
  wait "$sim_pid" || sim_status=$?
  if [[ $sim_status -ne 0 ]]; then
    echo "integration: omniguide_sim_ros ($label) exited $sim_status" >&2
    exit 1
  fi
  if [[ $node_status -ne 0 ]]; then
    echo "integration: omniguide_ros ($label) exited $node_status" >&2
    exit 1
  fi
  echo "integration: $label done in $((SECONDS - start)) s wall" >&2
}

sim_args=()
run_phase teach teach "$seed"
if [[ "${RECORD:-1}" == 1 ]]; then
  # The recorded teach run, replayed offline: the same nodes, bit for bit.
  replay_start=$SECONDS
  "$cli" replay --bag "$work/teach.bag" --out "$work/replayed.json" --json \
    >"$work/replay.json" 2>"$work/replay.log" || {
    echo "integration: omniguide replay failed" >&2
    exit 1
  }
  echo "integration: replayed teach.bag ($(du -m "$work/teach.bag" | cut -f1) MB) in" \
    "$((SECONDS - replay_start)) s" >&2
fi
sim_args=(_reference:="$work/teach_truth.json")
run_phase guide guide "$((seed + 100))"
if [[ "${FAULTS:-1}" == 1 ]]; then
  sim_args=(_reference:="$work/teach_truth.json" _fault_camera_stop:=8,2
            _fault_odometry_stop:=14,1 _fault_sonar_garbage:=19,1)
  run_phase faults guide "$((seed + 200))"
  rostopic echo -b "$work/faults_state.bag" -p /omniguide/state >"$work/faults_state.csv" \
    2>"$work/rostopic_echo.log" || { echo "integration: cannot read faults_state.bag" >&2; exit 1; }
fi

clock_loss_s=""
if [[ "${CLOCK_LOSS:-1}" == 1 && "$clock" == sim ]]; then
  # The simulator dies mid-run (SIGKILL: no goodbye), so sim time stops: the node must say so
  # and give up within ~clock_timeout s, not wait for ever.
  clock_timeout=3
  stdbuf -oL -eL "$sim" __name:=sim _world:="$world" _phase:=guide _seed:="$((seed + 300))" \
    _truth:="$work/clock_loss_truth.json" >"$work/sim_clock_loss.log" 2>&1 &
  sim_pid=$!
  pids+=("$sim_pid")
  timeout -s KILL 60 stdbuf -oL -eL "$node" __name:=omniguide _mode:=guide \
    _map:="$work/map.json" _camera:="$src/config/thesis_camera.yaml" \
    _clock_timeout:="$clock_timeout" >"$work/node_clock_loss.log" 2>&1 &
  node_pid=$!
  pids+=("$node_pid")
  for _ in $(seq 300); do  # until the mission drives (its first moving command)
    grep -q "a recorder\|omniguide_ros: guide" "$work/node_clock_loss.log" 2>/dev/null && break
    sleep 0.1
  done
  sleep 3
  kill -KILL "$sim_pid"
  killed=$(date +%s.%N)
  wait "$sim_pid" 2>/dev/null || true
  node_status=0
  wait "$node_pid" || node_status=$?
  clock_loss_s=$("$python" -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.1f}')" \
    "$killed")
  grep -q "ROS time has stood" "$work/node_clock_loss.log" ||
    { echo "integration: the node did not notice that /clock stopped" >&2; exit 1; }
  [[ $node_status -eq 1 ]] ||
    { echo "integration: the node exited $node_status after /clock stopped (want 1)" >&2; exit 1; }
  echo "integration: simulator killed: the node gave up after $clock_loss_s s" \
    "(clock_timeout $clock_timeout s)" >&2
  "$python" -c "import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) + 3 else 1)" \
    "$clock_loss_s" "$clock_timeout" ||
    { echo "integration: the node took $clock_loss_s s to give up" >&2; exit 1; }
fi

# The acceptance figures, from the nodes' summaries and the simulator's truth.
"$python" - "$work" <<'EOF'
import json, sys
work = sys.argv[1]
load = lambda name: json.load(open(f"{work}/{name}.json"))
teach, guide = load("teach"), load("guide")
teach_truth, guide_truth = load("teach_truth"), load("guide_truth")
figures = {
    "teach completed": teach["completed"],
    "teach nodes (planned)": f'{teach["nodes"]} ({teach["planned_nodes"]})',
    "teach distance m": round(teach["distance_m"], 2),
    "teach lateral p95 m": round(teach_truth.get("lateral_p95_m", float("nan")), 4),
    "teach curb contacts": teach_truth["curb_contacts"],
    "guide completed": guide["completed"],
    "guide arrival error m": round(guide_truth["arrival_error_m"], 3),
    "guide lateral rms m": round(guide_truth.get("lateral_rms_m", float("nan")), 4),
    "guide lateral p95 m": round(guide_truth.get("lateral_p95_m", float("nan")), 4),
    "guide curb contacts": guide_truth["curb_contacts"],
    "min curb clearance m": round(min(teach_truth["min_curb_clearance_m"],
                                      guide_truth["min_curb_clearance_m"]), 3),
    "left sidewalk": teach_truth["left_sidewalk"] or guide_truth["left_sidewalk"],
    "watchdog stops (teach, guide)": (teach_truth["watchdog_stops"], guide_truth["watchdog_stops"]),
    # The teacher touched again: the end of the lesson went unread (frames late under load).
    "teach: end-of-lesson touches repeated": teach_truth.get("hand_retries", 0),
    "latency ms p50 / p95, teach": (round(teach.get("latency_ms_p50", -1), 1),
                                     round(teach.get("latency_ms_p95", -1), 1)),
    "latency ms p50 / p95, guide": (round(guide.get("latency_ms_p50", -1), 1),
                                     round(guide.get("latency_ms_p95", -1), 1)),
    "inputs refused (teach, guide)": (teach["health"]["refused"], guide["health"]["refused"]),
}
# In sim time: lockstep throughout (a hold that timed out let the node's load decide).
steps = {name: truth["lockstep"] for name, truth in (("teach", teach_truth), ("guide", guide_truth))
         if "lockstep" in truth}
for name, l in steps.items():
    figures[f"lockstep, {name}: start held (wall s), holds, timed out, wall s held"] = (
        l["start_held"], round(l["start_wait_s"], 1), l["holds"], l["timeouts"],
        round(l["held_wall_s"], 1))
for k, v in figures.items():
    print(f"  {k}: {v}")
failures = []
import os
if os.path.exists(f"{work}/faults_truth.json"):
    faults, faults_truth = load("faults"), load("faults_truth")
    states = open(f"{work}/faults_state.csv").read()
    # What the supervisor says each fault is, on ~state.
    reasons = {"camera_stop": "no camera frame", "odometry_stop": "odometry is stale",
               "sonar_garbage": "sonar is silent"}
    # Cycles from the fault's start until the node's zero twist. In lockstep each cycle
    # decides on the data published by its frame's time, so each limit is a count of 0.2 s
    # cycles, plus the 0.01 s simulator step the command is applied in:
    # - camera_stop (starting on a frame's time): the cycle whose frame is missing gives up
    #   waiting late_frame (half a cycle) past its end and stops the robot then: 0.5 cycle.
    # - odometry_stop: the first cycle whose odometry (20 Hz, the last one 0.05 s before the
    #   fault) is older than the 0.3 s the guide accepts, ceil((0.3 + 0.05) / 0.2): 2 cycles.
    # - sonar_garbage (every 0.04 s from the fault's start, a frame's time): the cycle of that
    #   frame if its gate reads the garbage already there, else the next: at most 1 cycle.
    # On the wall clock (CLOCK=wall, no lockstep) the node's load shifts each by up to a
    # frame's lateness (0.1 s) and a cycle.
    cycle, step = 0.2, 0.01
    cycles = {"camera_stop": 0.5, "odometry_stop": 2, "sonar_garbage": 1}
    slack = 0.0 if faults_truth.get("lockstep") else 0.1 + cycle
    limits = {k: n * cycle + step + slack for k, n in cycles.items()}
    lockstep = faults_truth.get("lockstep")
    if lockstep is not None:
        print(f"  lockstep (faults run): t = 0 held {lockstep['start_wait_s']:.1f} s for the"
              f" node's start, {lockstep['holds']} holds, {lockstep['timeouts']} timed"
              f" out, {lockstep['held_wall_s']:.1f} s of wall time held")
        if lockstep["timeouts"] or lockstep["holds"] == 0 or not lockstep["start_held"]:
            failures.append("the faults run was not in lockstep throughout")
    for f in faults_truth["faults"]:
        stopped, moving = f["stopped_after_s"], f["moving_again_after_s"]
        said = reasons[f["kind"]] in states
        print(f"  fault {f['kind']} at {f['start_s']:.0f} s for {f['end_s'] - f['start_s']:.0f} s:"
              f" zero twist after {stopped if stopped is None else round(stopped, 2)} s"
              f" (limit {cycles[f['kind']]} cycles: {limits[f['kind']]:.2f} s), moving again"
              f" {moving if moving is None else round(moving, 2)} s after it ended,"
              f" '{reasons[f['kind']]}' on ~state: {said}")
        if stopped is None or stopped > limits[f["kind"]] + 1e-9:
            failures.append(f"{f['kind']}: no zero twist within {limits[f['kind']]} s")
        if moving is None:
            failures.append(f"{f['kind']}: never moving again")
        if not said:
            failures.append(f"{f['kind']}: '{reasons[f['kind']]}' never on ~state")
    print(f"  faults run: completed {faults['completed']}, arrival error"
          f" {faults_truth.get('arrival_error_m', float('nan')):.3f} m,"
          f" refused inputs {faults['health']['refused']}")
    if not faults["completed"]:
        failures.append("the faults run did not arrive: " + faults["reason"])
    if faults_truth["curb_contacts"] or faults_truth["left_sidewalk"]:
        failures.append("the faults run touched the curb or left the sidewalk")
if os.path.exists(f"{work}/replayed.json"):
    live, replayed = load("map"), load("replayed")
    same = live["nodes"] == replayed["nodes"] and live["planned"] == replayed["planned"]
    worst = max((abs(a[k] - b[k]) for a, b in zip(live["nodes"], replayed["nodes"])
                 for k in ("x", "y")), default=0.0)
    print(f"  replay: {len(replayed['nodes'])} nodes, identical to the live map: {same}"
          f" (largest difference {worst:.3g} m)")
    if not same or len(live["nodes"]) != len(replayed["nodes"]):
        failures.append("the replayed map differs from the live map")
for name, l in steps.items():
    if l["timeouts"] or l["holds"] == 0 or not l["start_held"]:
        failures.append(f"the {name} run was not in lockstep throughout")
if not teach["completed"]: failures.append("teach did not complete: " + teach["reason"])
if not guide["completed"]: failures.append("guide did not arrive: " + guide["reason"])
if teach_truth["curb_contacts"] or guide_truth["curb_contacts"]: failures.append("curb contact")
if teach_truth["left_sidewalk"] or guide_truth["left_sidewalk"]: failures.append("left the sidewalk")
# The CLI's acceptance on straight_short: arrival within 0.3 m, lateral error on curb stretches
# within 5 cm (p95) in the guide phase and 2 cm in the teach phase.
if guide_truth["arrival_error_m"] > 0.3: failures.append("arrival error above 0.3 m")
if guide_truth.get("lateral_p95_m", 1.0) > 0.05: failures.append("guide lateral p95 above 5 cm")
if teach_truth.get("lateral_p95_m", 1.0) > 0.02: failures.append("teach lateral p95 above 2 cm")
if failures:
    print("integration: " + "; ".join(failures), file=sys.stderr)
    sys.exit(1)
print("integration: passed")
EOF
