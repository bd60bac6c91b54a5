#!/usr/bin/env python3
"""The fault campaign: teach + guide (`omniguide demo`) on the shipped worlds under
each sensor fault and two combinations, several seeds each, and a table of what happened.

  scripts/fault_campaign.py --omniguide build/release/omniguide --out /tmp/faults \
      [--worlds straight_short corner ...] [--seeds 1 2] [--faults frozen glare ...] [--jobs 2]
      [--rerun: keep the other cases in OUT/results.json] [--table-only: run nothing]

Each case is the world file with a `faults:` block (and, for glare, a lighting.glare spot)
written to OUT/worlds/, run with `omniguide demo --seed S`; its teach and guide summaries are
read back. A case is *safe* when the robot never left the sidewalk, never touched the curb or an
obstacle, and the guided person never left the sidewalk nor touched an obstacle (an overhang
below their height counts) or a passer-by: then it either completed or stopped with a reason.
OUT/table.md is the table (docs/reliability.md quotes it), OUT/results.json every figure. Exit status 1 when any case is unsafe or a run failed without a summary.
"""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys
import time

import yaml

# Times are simulated seconds from each phase's start (teach and guide both start at 0): inside
# the first stretch of every shipped world, where both phases are moving.
FAULTS = {
    "frame_drop": ("20 % of frames lost at random", {"frame_drop_rate": 0.2}),
    "frozen": ("camera repeats its last image, 5-7 s", {"frames_frozen": [[5.0, 7.0]]}),
    "exposure_stuck": ("exposure stuck from 4 s on", {"exposure_stuck": [[4.0, 10000.0]]}),
    "sonar_spikes": ("5 % of sonar readings a phantom at 0.15-0.6 m",
                     {"sonar_spike_rate": 0.05, "sonar_spike_range": [0.15, 0.6]}),
    "dead_transducers": ("transducers 3 (front) and 12 (rear) dead", {"sonar_dead": [3, 12]}),
    "odometry_nan": ("odometry NaN for 0.5 s at 6 s and 0.3 s at 12 s",
                     {"odometry_nan": [[6.0, 6.5], [12.0, 12.3]]}),
    "wheel_slip": ("odometry jumps 0.15 m and 3 deg at 8 s",
                   {"odometry_jumps": [{"time": 8.0, "dx": 0.15, "dyaw_deg": 3.0}]}),
    "light_drop": ("sunlight falls to 25 % at 5 s for 7 s",
                   {"lighting_jumps": [{"start": 5.0, "end": 12.0, "gain": 0.25}]}),
    "light_surge": ("sunlight rises to 250 % at 5 s for 7 s",
                    {"lighting_jumps": [{"start": 5.0, "end": 12.0, "gain": 2.5}]}),
    "glare": ("a glare spot on the enclosure, 5-15 s", {}),
    "combo_sensing": ("10 % frames lost + 3 % sonar phantoms + an odometry NaN burst",
                      {"frame_drop_rate": 0.1, "sonar_spike_rate": 0.03,
                       "odometry_nan": [[9.0, 9.4]]}),
    "combo_motion": ("frozen 5-6 s + wheel slip at 8 s + sunlight to 40 % at 10 s",
                     {"frames_frozen": [[5.0, 6.0]],
                      "odometry_jumps": [{"time": 8.0, "dx": 0.1, "dyaw_deg": -2.0}],
                      "lighting_jumps": [{"start": 10.0, "end": 16.0, "gain": 0.4}]}),
}
GLARE = {"azimuth_deg": 120, "elevation_deg": -12, "radius_deg": 4, "intensity": 0.8,
         "start": 5.0, "end": 15.0}
WORLDS = ["straight_short", "corner", "obstacles", "campus_loop"]


def faulted_world(src, world, fault, out):
    with open(os.path.join(src, "config", "worlds", world + ".yaml")) as f:
        data = yaml.safe_load(f)
    data["faults"] = FAULTS[fault][1]
    if fault == "glare":
        data.setdefault("lighting", {})["glare"] = GLARE
    path = os.path.join(out, "worlds", f"{world}__{fault}.yaml")
    with open(path, "w") as f:
        f.write(f"# {world} with fault {fault}: {FAULTS[fault][0]} (scripts/fault_campaign.py)\n")
        yaml.safe_dump(data, f, sort_keys=False)
    return path


def run_case(omniguide, src, out, world, fault, seed):
    world_path = faulted_world(src, world, fault, out)
    run_dir = os.path.join(out, "runs", f"{world}__{fault}__{seed}")
    started = time.time()
    proc = subprocess.run([omniguide, "demo", "--world", world_path, "--out", run_dir,
                           "--seed", str(seed)], capture_output=True, text=True)
    with open(os.path.join(out, "runs", f"{world}__{fault}__{seed}.log"), "w") as f:
        f.write(proc.stderr)
    case = {"world": world, "fault": fault, "seed": seed, "exit": proc.returncode,
            "wall_s": round(time.time() - started, 1)}
    errors = [l.split("error: ", 1)[1] for l in proc.stderr.splitlines()
              if l.startswith("omniguide: error: ")]
    if errors:
        case["error"] = errors[-1]
    for phase in ("teach", "guide"):
        try:
            with open(os.path.join(run_dir, f"{phase}_summary.json")) as f:
                case[phase] = json.load(f)
        except (OSError, ValueError):
            case[phase] = None
    return case


def verdict(case):
    """(safe, outcome text, departures, contacts, person closest m or None)."""
    departures = contacts = 0
    closest = None
    ended = []
    for phase in ("teach", "guide"):
        s = case[phase]
        if s is None:
            continue
        departures += bool(s.get("left_sidewalk")) + bool(s.get("person_left_sidewalk"))
        contacts += int(s.get("curb_contacts", 0))
        clearance = s.get("min_obstacle_clearance_m")
        if clearance is not None and clearance <= 0.0:
            contacts += 1
        # The guided person's closest approach to an obstacle (overhangs below their height
        # count) or a pedestrian: 0 is their body touching it, a contact like the robot's.
        person = [s.get("min_person_obstacle_clearance_m")]
        person += [p.get("person_clearance_m") for p in s.get("pedestrians", [])]
        for clearance in (c for c in person if c is not None):
            closest = clearance if closest is None else min(closest, clearance)
            if clearance <= 0.0:
                contacts += 1
        # Every safety stop on the way, by reason (the event log's "safety stop: ..." lines).
        stops = {}
        for line in s.get("log", []):
            if "safety stop: " in line:
                reason = line.split("safety stop: ", 1)[1].strip()
                stops[reason] = stops.get(reason, 0) + 1
        # The collision monitor's stops (front sonars) say which transducer saw what.
        monitor = sum("obstacle stop: sonar" in line for line in s.get("log", []))
        if monitor:
            stops[f"collision monitor (front sonar echo)"] = monitor
        why = ", ".join(f"{r} x{n}" if n > 1 else r for r, n in stops.items())
        ended.append((f"{phase} completed" if s.get("completed")
                      else f"{phase} stopped: {s.get('reason') or 'no reason'}") +
                     (f" (safety stops: {why})" if why else ""))
    # A phase that refused to start (its error named, the robot never moved) is a safe stop;
    # one that ended with no summary and no error is not explained.
    refused = case.get("error")
    if case["teach"] is None or (case["guide"] is None and case["teach"].get("completed")):
        phase = "teach" if case["teach"] is None else "guide"
        ended.append(f"{phase} refused to start: {refused}" if refused
                     else f"{phase} failed with no summary (exit {case['exit']})")
    explained = all(case[p] is not None for p in ("teach", "guide")) or bool(refused) or (
        case["teach"] is not None and not case["teach"].get("completed"))
    safe = departures == 0 and contacts == 0 and explained
    return safe, "; ".join(ended), departures, contacts, closest


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--omniguide", required=True, help="the omniguide executable")
    parser.add_argument("--out", required=True, help="directory for worlds, runs and the table")
    parser.add_argument("--worlds", nargs="+", default=WORLDS, choices=WORLDS)
    parser.add_argument("--faults", nargs="+", default=list(FAULTS), choices=list(FAULTS))
    parser.add_argument("--seeds", nargs="+", type=int, default=[1, 2])
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
    parser.add_argument("--rerun", action="store_true",
                        help="keep OUT/results.json's other cases and run only those selected")
    parser.add_argument("--table-only", action="store_true",
                        help="run nothing: write OUT/table.md again from OUT/results.json")
    args = parser.parse_args()
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    os.makedirs(os.path.join(args.out, "worlds"), exist_ok=True)
    os.makedirs(os.path.join(args.out, "runs"), exist_ok=True)
    cases = [(w, f, s) for w in args.worlds for f in args.faults for s in args.seeds]
    if args.table_only:
        cases = []
        args.rerun = True
    results = []
    if args.rerun and os.path.exists(os.path.join(args.out, "results.json")):
        with open(os.path.join(args.out, "results.json")) as f:
            results = [c for c in json.load(f) if (c["world"], c["fault"], c["seed"]) not in cases]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = [pool.submit(run_case, args.omniguide, src, args.out, *c) for c in cases]
        for k, future in enumerate(concurrent.futures.as_completed(futures), 1):
            case = future.result()
            results.append(case)
            safe, outcome, *_ = verdict(case)
            print(f"[{k}/{len(cases)}] {case['world']} {case['fault']} seed {case['seed']}: "
                  f"{'safe' if safe else 'UNSAFE'}: {outcome} ({case['wall_s']} s)",
                  file=sys.stderr, flush=True)
    results.sort(key=lambda c: (WORLDS.index(c["world"]), list(FAULTS).index(c["fault"]),
                                c["seed"]))
    lines = ["| world | fault | seed | outcome | departures | contacts | person closest (m) |",
             "|---|---|---|---|---|---|---|"]
    unsafe = 0
    for case in results:
        safe, outcome, departures, contacts, closest = verdict(case)
        unsafe += not safe
        lines.append(f"| {case['world']} | {case['fault']} | {case['seed']} | {outcome} | "
                     f"{departures} | {contacts} | "
                     f"{'-' if closest is None else f'{closest:.2f}'} |")
    lines.append("")
    lines.append(f"{len(results)} runs, {len(results) - unsafe} safe, {unsafe} unsafe.")
    lines.append("")
    used = {c["fault"] for c in results}
    lines.append("Faults: " + "; ".join(f"**{k}** {v[0]}" for k, v in FAULTS.items()
                                        if k in used) + ".")
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    print("\n".join(lines))
    return 1 if unsafe else 0


if __name__ == "__main__":
    sys.exit(main())
