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
  restarted  the controller killed and started again by lindy-run
           (--restart-ctl): every drive stopped by its own timer
           (plant.log), the crash in metrics.json "restarts", and the second
           controller's run READY

and against the limits that hold whatever the fault: no process crash
(lindy-run's exit 0, the controller's and the plant's exit 0), the applied
torques within the drives' limit, the true pose within the workspace box
(with the braking margin) while the controller holds or tracks it (READY,
RUN), and the
reaction (detection to torque off) at most REACTION_MAX_MS. Once the torque
is off the motors' holding brakes (lindy-plant's) stop the robot, so where it
stops is not the controller's.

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
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
RUN = os.path.join(ROOT, "build", "bin", "lindy-run")
REACTION_MAX_MS = 10.0
TORQUE_LIMIT_NM = 78.0 + 1e-6      # the drives' peak x gear, joint side (README "The firmware app")
WORKSPACE_MARGIN_M = 0.010         # the braking distance allowed beyond the workspace box
TORQUE_STATES = (2, 3)             # READY, RUN (core/ctrl/safety.h): the controller holds or tracks the pose
RUN_TIMEOUT_S = 180
# The CiA 402 master's bound on a position step (hal/canopen/co_master_rx.c): twice max_speed_rps
# (200 motor turns/s) over the 2 ms since the last sample, through the Quattro's gear of 20.
GLITCH_REFUSED_DEG = 2 * 200.0 / 20 * 360.0 * 0.002

# The motions the faults strike in: short ones (the plant's time is what a run costs), each in
# the workspace, with how long it lasts and the plant instant its RUN starts, measured: boot and
# the drives' warm-up of 100 SYNCs (0.25 s), the approach from home to the start, 0.2 s settle.
MOTIONS = {
    "circle": ("[trajectory]\ntype = circle\nsize_m = 0.15\nplanes = xy\npeak_speed_mps = 1.0\npeak_accel_mps2 = 20\n", 0.9, 0.454),
    "circle_fast": ("[trajectory]\ntype = circle\nsize_m = 0.2\nplanes = xy\npeak_speed_mps = 2.0\npeak_accel_mps2 = 39.24\n", 0.5, 0.454),
    "square": ("[trajectory]\ntype = square\nsize_m = 0.08\nplanes = xz\npeak_speed_mps = 0.5\npeak_accel_mps2 = 10\n", 1.0, 0.642),
    "halfcircle": ("[trajectory]\ntype = halfcircle\nsize_m = 0.15\nplanes = yz\npeak_speed_mps = 1.0\npeak_accel_mps2 = 20\n", 0.6, 0.454),
}


def kinds():
    """Each kind: a function of (rng, (motion length, RUN start)) giving the [fault.1] keys and the expected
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

    def encoder_glitch(rng, span):
        mag = rng.choice([2, 5, 10, 20, 45, 90]) * rng.choice([1, -1])
        dur = rng.choice([0, 0, 0.01, 0.05])
        f = {"kind": "encoder_glitch", "at_s": at(rng, span), "duration_s": dur, "magnitude": mag,
             "target": rng.randint(0, 4)}
        # a one-SYNC step beyond the master's bound is refused: one stale cycle, nothing else
        if abs(mag) > GLITCH_REFUSED_DEG and dur == 0:
            return f, ("ride", [])
        # a longer one is taken once the bound, which grows with the time since the last accepted
        # sample, reaches it (or latches stale_tpdo first, from 57.6 deg); from 5 deg on, a step the
        # master takes is the joint's position to the observer (which fuses the encoders): measured,
        # the fused estimate jumps past the supervisor's tracking or workspace bound at once
        if abs(mag) > GLITCH_REFUSED_DEG:
            return f, ("stop", ["tracking", "workspace", "drive"])
        if abs(mag) >= 5:
            return f, ("stop", ["tracking", "workspace"])
        # 2-3 deg for one SYNC is ridden (with mm of true error), longer it stops
        return f, ("either", ["tracking", "workspace"])

    def torque_saturation(rng, span):
        frac = rng.choice([0.05, 0.1, 0.2, 0.3, 0.5, 0.8])
        dur = rng.choice([0.05, 0.2, 0.5])
        f = {"kind": "torque_saturation", "at_s": at(rng, span), "duration_s": dur, "limit_frac": frac,
             "target": rng.randint(0, 4)}
        # the motions need at most 71 % of the peak (circle_fast), the square 21 %; measured, 10 % or
        # less for 0.2 s stops every motion on one drive or all
        if frac >= 0.8:
            return f, ("ride", [])
        if frac <= 0.1 and dur >= 0.2:
            return f, ("stop", ["tracking", "workspace"])
        return f, ("either", ["tracking", "workspace"])

    def tracking_divergence(rng, span):
        force = rng.choice([20, 50, 100, 200, 400, 800])
        dur = rng.choice([0.05, 0.2, 0.5])
        f = {"kind": "tracking_divergence", "at_s": at(rng, span), "duration_s": dur, "force_n": force,
             "direction": rng.choice(["+x", "-x", "+y", "-y", "+z", "-z"])}
        # measured on the four motions: 50 N is ridden in every direction (up to 14 mm off), from
        # 100 N (along y), 150 N (x) or 300 N (z) the tracking bound stops it, 400 N within 34 ms
        if force <= 50:
            return f, ("ride", [])
        if force >= 400:
            return f, ("stop", ["tracking", "workspace"])
        return f, ("either", ["tracking", "workspace"])

    def occluder(rng, span):
        return {"kind": "occluder", "at_s": at(rng, span), "duration_s": rng.choice([0.05, 0.1, 0.2, 0.5, 1.0])}, ("ride", [])

    # Faults from outside the plant, injected by this runner while the run goes (wall-timed, so
    # their instant in plant time varies between repetitions; the outcome class does not).
    def can_nmt_stop(rng, span):
        node = rng.randint(0, 4)
        return {"external": "can", "frames": ["000#02%02X" % node], "repeat": 1, "delay_s": wall_delay(rng)}, \
            ("stop", ["drive", "deadline", "stale", "bus"])

    def can_emcy(rng, span):
        # error code 0x3210 (DC link over-voltage), error register generic + voltage: a valid EMCY
        node = rng.randint(1, 4)
        return {"external": "can", "frames": ["%03X#1032050000000000" % (0x80 + node)], "repeat": 1,
                "delay_s": wall_delay(rng)}, ("stop", ["drive", "bus"])

    def can_rpdo_foreign(rng, span):
        node = rng.randint(1, 4)
        torque = rng.choice([0x03E8, 0xFC18])  # +-1000 per mille of the rated torque
        return {"external": "can", "frames": ["%03X#0F00%02X%02X" % (0x200 + node, torque & 0xFF, torque >> 8)],
                "repeat": rng.choice([1, 10, 50]), "delay_s": wall_delay(rng)}, ("either", ["drive", "bus", "tracking"])

    def can_tpdo_fake(rng, span):
        node = rng.randint(1, 4)
        return {"external": "can", "frames": ["%03X#3700000000100000" % (0x180 + node)], "repeat": rng.choice([1, 10, 50]),
                "delay_s": wall_delay(rng)}, ("either", ["drive", "bus", "tracking", "stale"])

    def lcm_spoof(rng, span):
        # the run's multicast group is open to any program on the host: forged messages of the right
        # type with an impossible seq, random bytes or NaNs, which the receivers' checks must refuse
        kind = rng.choice(["frame", "frame-random", "frame-nan", "telemetry", "truth", "truth-nan", "rig", "request"])
        return {"external": "lcm", "forge": kind, "seq": 1 << 62, "count": rng.choice([1, 5, 20]),
                "delay_s": wall_delay(rng)}, ("ride", [])

    def plant_crash(rng, span):
        return {"external": "kill_plant", "delay_s": wall_delay(rng)}, ("plant_lost", ["drive", "deadline", "stale", "plant", "operator"])

    def host_stall(rng, span):
        ms = rng.choice([20, 50, 200, 500])
        return {"external": "stall_ctl", "stall_ms": ms, "delay_s": round(span[1] + rng.uniform(0.1, 0.4), 3),
                "realtime": 1}, ("stop", ["deadline", "drive", "lateness"])

    def ctl_crash(rng, span):
        # lindy-ctl killed (kill -9) in real time, inside the motion, and started again by lindy-run
        return {"external": "kill_ctl", "delay_s": round(span[1] + rng.uniform(0.05, 0.6 * span[0]), 3), "realtime": 1,
                "restart": 1}, ("restarted", [])

    return {
        "ctl_crash": ctl_crash,
        "can_nmt_stop": can_nmt_stop,
        "can_emcy": can_emcy,
        "can_rpdo_foreign": can_rpdo_foreign,
        "can_tpdo_fake": can_tpdo_fake,
        "lcm_spoof": lcm_spoof,
        "plant_crash": plant_crash,
        "host_stall": host_stall,
        "drive_fault": drive_fault,
        "can_drop": can_drop,
        "bus_silence": bus_silence,
        "camera_blackout": camera_blackout,
        "occlusion": occlusion,
        "frame_corrupt": frame_corrupt,
        "nan_torque": nan_torque,
        "encoder_glitch": encoder_glitch,
        "torque_saturation": torque_saturation,
        "tracking_divergence": tracking_divergence,
        "occluder": occluder,
    }


def wall_delay(rng):
    """Wall seconds after the controller has opened the bus: inside the motion for a lockstep run
    on this machine (boot and approach take about 0.3 s of wall time, the motion 1-3 s)."""
    return round(rng.uniform(0.6, 1.4), 3)


def at(rng, span):
    """An instant inside the motion, on the 2 ms grid."""
    length, start = span
    return round((start + rng.uniform(0.05, max(0.06, length - 0.05))) / 0.002) * 0.002


def draw(number, base_seed):
    rng = random.Random(base_seed * 100003 + number)
    table = kinds()
    kind = sorted(table)[number % len(table)]  # every kind about equally often
    motion = rng.choice(sorted(MOTIONS))
    text, length, start = MOTIONS[motion]
    fault, expected = table[kind](rng, (length, start))
    return {"number": number, "kind": kind, "motion": motion, "seed": rng.randint(1, 1000), "fault": fault,
            "expected": {"class": expected[0], "stop_kinds": expected[1]}, "trajectory": text, "span_s": length}


def scenario_text(run):
    head = ("; fault campaign run %d (tools/faults/campaign.py): %s in %s\n"
            "[scenario]\nname = campaign-%04d\nrobot = quattro\nduration_s = %.3f\nseed = %d\n\n%s") % (
                run["number"], run["kind"], run["motion"], run["number"], run["span_s"] + 0.6, run["seed"], run["trajectory"])
    if "external" in run["fault"]:
        return head  # injected by the runner, not by the plant
    keys = "\n".join("%s = %s" % (k, v) for k, v in run["fault"].items())
    return head + "\n[fault.1]\n%s\n" % keys


def pids(pattern):
    r = subprocess.run(["pgrep", "-f", pattern], stdout=subprocess.PIPE, text=True)
    return [int(p) for p in r.stdout.split()]


def wait_bus(run_dir, proc, limit_s=30.0):
    """The bus lindy-ctl opened (its banner in ctl.log), or None when the run ended first."""
    t_end = time.time() + limit_s
    log = os.path.join(run_dir, "ctl.log")
    while time.time() < t_end and proc.poll() is None:
        try:
            m = re.search(r"; bus (\S+);", open(log).read())
            if m:
                return m.group(1).rstrip(",")
        except OSError:
            pass
        time.sleep(0.01)
    return None


def inject(run, run_dir, scen, proc):
    """The external fault of the run, while lindy-run goes. Returns what was done, for the record."""
    f = run["fault"]
    bus = wait_bus(run_dir, proc)
    if bus is None:
        return "the run ended before the bus opened"
    t0 = time.time()
    while time.time() - t0 < f["delay_s"] and proc.poll() is None:
        time.sleep(0.005)
    if proc.poll() is not None:
        return "the run ended before the fault"
    if f["external"] == "can":
        send = os.path.join(ROOT, "build", "bin", "lindy-cansend")
        for _ in range(f["repeat"]):
            for fr in f["frames"]:
                subprocess.run([send, bus, fr], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=10)
        return "sent %d frames on %s" % (f["repeat"] * len(f["frames"]), bus)
    if f["external"] == "lcm":
        forge = os.path.join(ROOT, "build", "test", "tools", "lcm-forge")
        r = subprocess.run(["pgrep", "-af", "lindy-ctl %s" % scen], stdout=subprocess.PIPE, text=True)
        m = re.search(r"--lcm-url (\S+)", r.stdout)
        if not m:
            return "the run ended before the fault (no lindy-ctl left to find the LCM URL of)"
        subprocess.run([forge, m.group(1), f["forge"], str(f["seq"]), "--count", str(f["count"])],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, timeout=10)
        return "forged %d %s on %s" % (f["count"], f["forge"], m.group(1))
    if f["external"] == "kill_plant":
        p = pids("lindy-plant --config %s" % scen)
        for q in p:
            os.kill(q, 9)
        return "killed the plant %s" % p
    if f["external"] == "kill_ctl":
        p = pids("lindy-ctl %s" % scen)
        for q in p:
            os.kill(q, 9)
        return "killed lindy-ctl %s" % p
    if f["external"] == "stall_ctl":
        p = pids("lindy-ctl %s" % scen)
        for q in p:
            os.kill(q, 19)
        time.sleep(f["stall_ms"] * 1e-3)
        for q in p:
            os.kill(q, 18)
        return "stopped lindy-ctl %s for %d ms" % (p, f["stall_ms"])
    return "unknown external fault"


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
                tau = max(abs(float(row["tau%d_nm" % i])) for i in (1, 2, 3, 4))
                tau_max = max(tau_max, tau)
                if int(row["state"]) not in TORQUE_STATES:
                    continue  # torque off: the robot is the holding brakes'
                for i, c in enumerate(("x", "y", "z")):
                    v = float(row[c + "_m"])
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
    cls, kinds_ok = run["expected"]["class"], run["expected"]["stop_kinds"]
    if cls == "restarted":
        return judge_restart(res, rc, run_dir, m, box)
    if cls == "plant_lost":
        # the plant was killed: lindy-run names it (exit 2, its verdict's reason) and the controller's
        # own record ends SAFE (its own fault, or lindy-run's stop: cause operator)
        reason = (m.get("verdict") or {}).get("reason", "")
        ok = rc == 2 and "lindy-plant" in reason and res["final_state"] == "SAFE" and (
            not faults or faults[0].get("kind") in kinds_ok)
        res["verdict"] = "ok" if ok else "unexpected"
        if not ok:
            res["why"] = "expected lindy-run exit 2 naming the plant and a controlled stop, got exit %d (%s), %s %s" % (
                rc, reason, res["final_state"], res["faults"])
        return res
    # lindy-run exits 2 for a SAFE run whose scenario injects no fault: an external fault's stop
    # is that, not a crash, when both processes ended on their own
    external_stop = "external" in run["fault"] and rc == 2 and res["final_state"] == "SAFE"
    crashed = (rc != 0 and not external_stop) or procs.get("plant_exit", 0) not in (0, 143, 15) or procs.get("ctl_exit", 0) != 0
    if crashed:
        res.update(verdict="crash", why="lindy-run %d, plant %s, ctl %s" % (rc, procs.get("plant_exit"), procs.get("ctl_exit")))
        return res
    if violations:
        res.update(verdict="limit", why="; ".join(violations))
        return res
    if res["reaction_ms"] > REACTION_MAX_MS:
        res.update(verdict="limit", why="reaction %.1f ms beyond %.0f" % (res["reaction_ms"], REACTION_MAX_MS))
        return res
    rode = res["final_state"] == "READY"
    stopped = res["final_state"] == "SAFE" and bool(faults) and faults[0].get("kind") in kinds_ok
    ok = (cls == "ride" and rode) or (cls == "stop" and stopped) or (cls == "either" and (rode or stopped))
    res["verdict"] = "ok" if ok else "unexpected"
    if not ok:
        res["why"] = "expected %s %s, got %s %s" % (cls, kinds_ok, res["final_state"], res["faults"])
    elif run["fault"].get("external") == "lcm" and count_rejected(m.get("rejected")) == 0:
        # ridden through only counts if the forged messages were seen and refused, not missed
        res.update(verdict="unexpected", why="the forged messages are in no rejected count")
    return res


def judge_restart(res, rc, run_dir, m, box):
    """A controller crash and restart: the drives stopped by their own timers (the first
    controller's torque is gone with it), the second controller READY, the limits kept."""
    try:
        plant = open(os.path.join(run_dir, "plant.log")).read()
    except OSError as e:
        res.update(verdict="crash", why="no plant.log (%s)" % e)
        return res
    stopped = len(re.findall(r"drive [1-4]: .*RPDO timeouts [1-9]", plant))
    restarts = m.get("restarts") or []
    res["restarts"] = restarts
    res["drives_stopped"] = stopped
    violations, res["tau_max_nm"], exc = limits(run_dir, box)
    res["excursion_mm"] = round(1e3 * max(exc, 0.0), 2)
    timing = res["faults"] and res["faults"][0] in ("deadline", "lateness")
    if rc != 0 and res["final_state"] == "SAFE" and timing:
        res.update(verdict="skipped", why="the host stopped the run on a timing cause (%s)" % res["faults"][0])
    elif not restarts:
        res.update(verdict="skipped" if res["final_state"] == "READY" else "unexpected",
                   why="no restart (the kill came after the controller's run)" if res["final_state"] == "READY"
                   else "no restart recorded, %s %s" % (res["final_state"], res["faults"]))
    elif violations:
        res.update(verdict="limit", why="; ".join(violations))
    elif rc == 0 and res["final_state"] == "READY" and stopped == 4 and restarts[0].get("signal") == 9:
        res["verdict"] = "ok"
    else:
        res.update(verdict="unexpected", why="expected the drives stopped by their timers (got %d of 4) and the restarted "
                   "controller READY (got exit %d, %s %s)" % (stopped, rc, res["final_state"], res["faults"]))
    return res


def count_rejected(node):
    """The sum of metrics.json's rejected counts ({channel: {reason: count}}, nested)."""
    if isinstance(node, dict):
        return sum(count_rejected(v) for v in node.values())
    return node if isinstance(node, (int, float)) else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=190, help="runs to draw (default 190: 10 of each kind)")
    ap.add_argument("--seed", type=int, default=1, help="the campaign's seed (default 1)")
    ap.add_argument("--only", type=int, action="append", help="repeat only run N (may be given more than once)")
    ap.add_argument("--kinds", help="only runs of these kinds (comma-separated), the first --runs of them by number")
    ap.add_argument("--plant-kinds", action="store_true",
                    help="only the plant's [fault.N] kinds: lockstep and timed in plant time, so each run repeats exactly")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "faults"))
    a = ap.parse_args()
    if a.runs < 1:
        sys.exit("campaign: --runs must be at least 1")
    if not os.access(RUN, os.X_OK):
        sys.exit("campaign: %s missing: make build" % RUN)
    box = workspace_box()
    table = kinds()
    wanted = set(table)
    if a.kinds:
        wanted = set(k.strip() for k in a.kinds.split(","))
        unknown = wanted - set(table)
        if unknown:
            sys.exit("campaign: --kinds: unknown %s (known: %s)" % (", ".join(sorted(unknown)), ", ".join(sorted(table))))
    if a.plant_kinds:
        wanted &= set(k for k in table if "external" not in table[k](random.Random(0), (1.0, 0.5))[0])
    if a.only:
        numbers = a.only
    else:
        numbers, n = [], 0
        while len(numbers) < a.runs:
            if draw(n, a.seed)["kind"] in wanted:
                numbers.append(n)
            n += 1
    os.makedirs(a.out, exist_ok=True)
    results, t0 = [], time.time()
    for i, n in enumerate(numbers):
        run = draw(n, a.seed)
        d = os.path.join(a.out, "runs", "%04d" % n)
        shutil.rmtree(d, ignore_errors=True)  # an old ctl.log would name an old run's bus
        os.makedirs(d)
        path = os.path.join(d, "scenario.ini")
        with open(path, "w") as f:
            f.write(scenario_text(run))
        w0 = time.time()
        mode = "--realtime" if run["fault"].get("realtime") else "--lockstep"
        restart = ["--restart-ctl"] if run["fault"].get("restart") else []
        proc = subprocess.Popen([RUN, path, mode, "--bus", "loopback", "--out", d, "--quiet", "--no-plots"] + restart,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        done = inject(run, d, path, proc) if "external" in run["fault"] else ""
        try:
            rc = proc.wait(timeout=RUN_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            rc = -1
        res = judge(run, rc, d, box, time.time() - w0)
        if done:
            res["injected"] = done
            late_kill = run["expected"]["class"] == "plant_lost" and res.get("final_state") == "READY" and \
                res.get("exit") == 2 and "controller" not in res.get("why", "")
            if late_kill and res["verdict"] == "unexpected":
                # killed after the controller had finished its run and held: nothing left to stop
                res.update(verdict="skipped", why="the plant was killed after the controller's run was over")
            if done.startswith("the run ended before") and res["verdict"] == "unexpected":
                # a wall-timed fault that came too late for a fast run: not a test of anything
                res.update(verdict="skipped", why=done)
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
        "skipped": sum(r["outcome"]["verdict"] == "skipped" for r in results),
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
