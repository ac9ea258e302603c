#!/usr/bin/python3
"""The randomised fault campaign (README "Fault campaign"): `make faults`.

Draws runs from the fault kinds x time x duration x rate x target x
trajectory x seed, each run from its own number (run N always draws the same
scenario, so any run can be repeated alone with --only N), writes each
scenario, runs it through lindy-run in lockstep, and judges it against the
outcome its fault should have:

  ride     the run rides the fault through: final state READY
  stop     the controller stops the robot: final state SAFE, and the first
           recorded fault is of one of the named kinds
  either   ride, or stop with one of the named kinds (a fault near a limit
           whose outcome depends on the draw)

and against the limits that hold whatever the fault: no process crash
(lindy-run's exit 0, the controller's and the plant's exit 0), the applied
torques within the drives' limit, the true pose within the workspace box
(with the braking margin), and the reaction (detection to torque off) at
most REACTION_MAX_MS.

Writes build/faults/campaign.json: runs, crashes, limit_violations,
unexpected, max_reaction_ms, per kind counts, and the list of runs (number,
scenario, kind, parameters, expected, outcome, verdict).
"""
import argparse
import csv
import json
import math
import os
import random
import re
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUN = os.path.join(ROOT, "build", "bin", "lindy-run")
REACTION_MAX_MS = 10.0
TORQUE_LIMIT_NM = 78.0 + 1e-6      # the drives' peak x gear, joint side (README "The firmware app")
WORKSPACE_MARGIN_M = 0.010         # the braking distance allowed beyond the workspace box
RUN_TIMEOUT_S = 180

# The motions the faults strike in: short ones (the plant's time is what a run costs), each in
# the workspace, with the instant RUN starts (after boot, approach and settle) and how long it lasts.
MOTIONS = {
    "circle": ("[trajectory]\ntype = circle\nsize_m = 0.15\nplanes = xy\npeak_speed_mps = 1.0\npeak_accel_mps2 = 20\n", 0.9),
    "circle_fast": ("[trajectory]\ntype = circle\nsize_m = 0.2\nplanes = xy\npeak_speed_mps = 2.0\npeak_accel_mps2 = 39.24\n", 0.5),
    "square": ("[trajectory]\ntype = square\nsize_m = 0.08\nplanes = xz\npeak_speed_mps = 0.5\npeak_accel_mps2 = 10\n", 1.0),
    "halfcircle": ("[trajectory]\ntype = halfcircle\nsize_m = 0.15\nplanes = yz\npeak_speed_mps = 1.0\npeak_accel_mps2 = 20\n", 0.6),
}
RUN_START_S = 0.35  # plant time by which every motion above has started (boot 0.05-0.1 s + approach + 0.2 s settle)


def kinds():
    """Each kind: a function of (rng, motion length) giving the [fault.1] keys and the expected
    outcome (class, kinds of the first recorded fault when it stops)."""

    def drive_fault(rng, span):
        return {"kind": "drive_fault", "at_s": at(rng, span), "target": rng.randint(1, 4)}, ("stop", ["drive"])

    def can_drop(rng, span):
        rate = rng.choice([0.01, 0.02, 0.05, 0.1, 0.3, 0.6, 1.0])
        dur = rng.choice([0.05, 0.2, 0.5])
        f = {"kind": "can_drop", "at_s": at(rng, span), "duration_s": dur, "rate": rate, "target": rng.randint(0, 4)}
        if rate <= 0.05:
            return f, ("ride", [])
        if rate >= 0.6 and dur >= 0.2:
            return f, ("stop", ["drive", "deadline", "stale"])
        return f, ("either", ["drive", "deadline", "stale"])

    def bus_silence(rng, span):
        dur = rng.choice([0.004, 0.02, 0.1, 0.3])
        f = {"kind": "bus_silence", "at_s": at(rng, span), "duration_s": dur}
        if dur <= 0.004:
            return f, ("either", ["drive", "deadline", "stale"])
        return f, ("stop", ["drive", "deadline", "stale"])

    def camera_blackout(rng, span):
        dur = rng.choice([0.01, 0.06, 0.15, 0.4, 0.8])
        f = {"kind": "camera_blackout", "at_s": at(rng, span), "duration_s": dur}
        # encoder-only after 8 missed frames, a stop after degraded_max_s = 0.2 s of it
        if dur <= 0.15:
            return f, ("ride", [])
        if dur >= 0.4:
            return f, ("stop", ["camera"])
        return f, ("either", ["camera"])

    def occlusion(rng, span):
        f = {"kind": "occlusion", "at_s": at(rng, span), "duration_s": rng.choice([0.05, 0.2, 0.5]), "target": rng.randint(1, 4)}
        return f, ("ride", [])

    def frame_corrupt(rng, span):
        rate = rng.choice([0.05, 0.2, 0.5, 1.0])
        dur = rng.choice([0.05, 0.2, 0.5])
        f = {"kind": "frame_corrupt", "at_s": at(rng, span), "duration_s": dur, "rate": rate}
        if rate * dur >= 0.2:
            return f, ("either", ["camera"])
        return f, ("ride", [])

    def nan_torque(rng, span):
        return {"kind": "nan_torque", "at_s": at(rng, span), "target": rng.randint(0, 4)}, ("stop", ["nonfinite"])

    return {
        "drive_fault": drive_fault,
        "can_drop": can_drop,
        "bus_silence": bus_silence,
        "camera_blackout": camera_blackout,
        "occlusion": occlusion,
        "frame_corrupt": frame_corrupt,
        "nan_torque": nan_torque,
    }


def at(rng, span):
    """An instant inside the motion, on the 2 ms grid."""
    return round((RUN_START_S + rng.uniform(0.05, max(0.06, span - 0.05))) / 0.002) * 0.002


def draw(number, base_seed):
    rng = random.Random(base_seed * 100003 + number)
    table = kinds()
    kind = sorted(table)[number % len(table)]  # every kind about equally often
    motion = rng.choice(sorted(MOTIONS))
    text, span = MOTIONS[motion]
    fault, expected = table[kind](rng, span)
    return {"number": number, "kind": kind, "motion": motion, "seed": rng.randint(1, 1000), "fault": fault,
            "expected": {"class": expected[0], "stop_kinds": expected[1]}, "trajectory": text, "span_s": span}


def scenario_text(run):
    keys = "\n".join("%s = %s" % (k, v) for k, v in run["fault"].items())
    return ("; fault campaign run %d (tools/faults/campaign.py): %s in %s\n"
            "[scenario]\nname = campaign-%04d\nrobot = quattro\nduration_s = %.3f\nseed = %d\n\n%s\n"
            "[fault.1]\n%s\n") % (run["number"], run["kind"], run["motion"], run["number"], run["span_s"] + 0.6,
                                 run["seed"], run["trajectory"], keys)


def workspace_box():
    """The Quattro's workspace box, from its parameter set (the supervisor's own limits)."""
    src = open(os.path.join(ROOT, "core", "robot", "params_quattro.c")).read()
    lo = re.search(r"\.work_min\s*=\s*\{([^}]*)\}", src)
    hi = re.search(r"\.work_max\s*=\s*\{([^}]*)\}", src)
    if not lo or not hi:
        sys.exit("campaign: cannot read the workspace box from core/robot/params_quattro.c")
    return [float(v) for v in lo.group(1).split(",")], [float(v) for v in hi.group(1).split(",")]


def limits(run_dir, box):
    """Torque beyond the drives' limit and true positions outside the box: (violations, max |tau|, worst excursion m)."""
    lo, hi = box
    out, tau_max, excursion = [], 0.0, 0.0
    try:
        with open(os.path.join(run_dir, "run.csv")) as f:
            for row in csv.DictReader(f):
                tau = max(abs(float(row["tau%d" % i])) for i in (1, 2, 3, 4))
                tau_max = max(tau_max, tau)
                for i, c in enumerate(("x", "y", "z")):
                    v = float(row[c])
                    excursion = max(excursion, lo[i] - v, v - hi[i])
    except (OSError, KeyError, ValueError) as e:
        return ["run.csv unreadable: %s" % e], tau_max, excursion
    if tau_max > TORQUE_LIMIT_NM:
        out.append("torque %.3f Nm beyond %.1f" % (tau_max, TORQUE_LIMIT_NM))
    if excursion > WORKSPACE_MARGIN_M:
        out.append("true pose %.1f mm outside the workspace box" % (1e3 * excursion))
    return out, tau_max, excursion


def judge(run, rc, run_dir, box, wall_s):
    res = {"exit": rc, "wall_s": round(wall_s, 2)}
    try:
        m = json.load(open(os.path.join(run_dir, "metrics.json")))
    except (OSError, ValueError) as e:
        res.update(verdict="crash", why="no readable metrics.json (%s)" % e)
        return res
    procs = m.get("processes", {})
    faults = m.get("faults", [])
    res["final_state"] = m.get("final_state")
    res["faults"] = [f.get("kind") for f in faults]
    res["reaction_ms"] = max([f.get("reaction_ms", 0.0) or 0.0 for f in faults] or [0.0])
    violations, res["tau_max_nm"], exc = limits(run_dir, box)
    res["excursion_mm"] = round(1e3 * max(exc, 0.0), 2)
    crashed = rc not in (0,) or procs.get("plant_exit", 0) not in (0, 143, 15) or procs.get("ctl_exit", 0) != 0
    if crashed:
        res.update(verdict="crash", why="lindy-run %d, plant %s, ctl %s" % (rc, procs.get("plant_exit"), procs.get("ctl_exit")))
        return res
    if violations:
        res.update(verdict="limit", why="; ".join(violations))
        return res
    if res["reaction_ms"] > REACTION_MAX_MS:
        res.update(verdict="limit", why="reaction %.1f ms beyond %.0f" % (res["reaction_ms"], REACTION_MAX_MS))
        return res
    cls, kinds_ok = run["expected"]["class"], run["expected"]["stop_kinds"]
    rode = res["final_state"] == "READY"
    stopped = res["final_state"] == "SAFE" and bool(faults) and faults[0].get("kind") in kinds_ok
    ok = (cls == "ride" and rode) or (cls == "stop" and stopped) or (cls == "either" and (rode or stopped))
    res["verdict"] = "ok" if ok else "unexpected"
    if not ok:
        res["why"] = "expected %s %s, got %s %s" % (cls, kinds_ok, res["final_state"], res["faults"])
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=105, help="runs to draw (default 105: 15 of each kind)")
    ap.add_argument("--seed", type=int, default=1, help="the campaign's seed (default 1)")
    ap.add_argument("--only", type=int, action="append", help="repeat only run N (may be given more than once)")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "faults"))
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("campaign: --runs must be at least 1")
    if not os.access(RUN, os.X_OK):
        sys.exit("campaign: %s missing: make build" % RUN)
    box = workspace_box()
    numbers = a.only if a.only else list(range(a.runs))
    os.makedirs(a.out, exist_ok=True)
    results, t0 = [], time.time()
    for i, n in enumerate(numbers):
        run = draw(n, a.seed)
        d = os.path.join(a.out, "runs", "%04d" % n)
        os.makedirs(d, exist_ok=True)
        path = os.path.join(d, "scenario.ini")
        with open(path, "w") as f:
            f.write(scenario_text(run))
        w0 = time.time()
        try:
            rc = subprocess.run([RUN, path, "--lockstep", "--bus", "loopback", "--out", d, "--quiet", "--no-plots"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=RUN_TIMEOUT_S).returncode
        except subprocess.TimeoutExpired:
            rc = -1
        res = judge(run, rc, d, box, time.time() - w0)
        if rc == -1:
            res.update(verdict="crash", why="no end within %d s" % RUN_TIMEOUT_S)
        entry = {k: run[k] for k in ("number", "kind", "motion", "seed", "fault", "expected")}
        entry["scenario"] = os.path.relpath(path, ROOT)
        entry["outcome"] = res
        results.append(entry)
        print("faults: %3d/%d run %4d %-16s %-11s -> %-6s %-10s %s" % (i + 1, len(numbers), n, run["kind"], run["motion"],
              res.get("final_state"), res["verdict"], res.get("why", "")), flush=True)
    by_kind = {}
    for r in results:
        k = by_kind.setdefault(r["kind"], {"runs": 0, "ok": 0, "ride": 0, "stop": 0})
        k["runs"] += 1
        k["ok"] += r["outcome"]["verdict"] == "ok"
        k["ride"] += r["outcome"].get("final_state") == "READY"
        k["stop"] += r["outcome"].get("final_state") == "SAFE"
    summary = {
        "seed": a.seed,
        "runs": len(results),
        "crashes": sum(r["outcome"]["verdict"] == "crash" for r in results),
        "limit_violations": sum(r["outcome"]["verdict"] == "limit" for r in results),
        "unexpected": sum(r["outcome"]["verdict"] == "unexpected" for r in results),
        "max_reaction_ms": max([r["outcome"].get("reaction_ms", 0.0) for r in results] or [0.0]),
        "max_torque_nm": max([r["outcome"].get("tau_max_nm", 0.0) for r in results] or [0.0]),
        "max_excursion_mm": max([r["outcome"].get("excursion_mm", 0.0) for r in results] or [0.0]),
        "wall_s": round(time.time() - t0, 1),
        "by_kind": by_kind,
        "list": results,
    }
    with open(os.path.join(a.out, "campaign.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print("faults: %d runs, %d crashes, %d limit violations, %d unexpected; max reaction %.1f ms; %s" %
          (summary["runs"], summary["crashes"], summary["limit_violations"], summary["unexpected"],
           summary["max_reaction_ms"], os.path.join(a.out, "campaign.json")))
    return 0 if summary["crashes"] == summary["limit_violations"] == summary["unexpected"] == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
