#!/usr/bin/python3
"""The soak run (README "Soak", `make soak`): lindy-run in real time on a long
scenario (scenarios/soak-circle.ini, 10 minutes), with the resident memory of
the plant and the controller sampled every second, then three checks:

  gaps     0 telemetry and ground-truth sequence gaps (metrics.json
           lost_messages), and one telemetry record per controller cycle
  rss      flat: after a warm-up, neither process grows by more than
           --rss-tol-kb, and the least-squares slope of the samples after
           the warm-up stays below --slope-tol-kb-min
  late     every late cycle counted: the late cycles of ctl.json
           (late_cycles_torque + late_cycles_idle) equal the ones recounted
           from the telemetry's wake-up times, to within the cycles whose
           SYNC interval lies within 0.1 ms of the threshold

Writes OUT/rss.csv (t_s and VmRSS in KiB of lindy-run, lindy-plant and
lindy-ctl), OUT/soak.json (the figures and the verdict) and the run's own
outputs in OUT/run/. Exit status 0 when every check holds, 1 otherwise, 2 when
the run itself failed.
"""
import argparse
import csv
import json
import os
import signal
import subprocess
import sys
import time

PERIOD_US = 2000.0


def rss_kb(pid):
    """VmRSS of pid in KiB, None once it has gone."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1])
    except OSError:
        return None
    return None


def children(pid):
    """{comm: pid} of the direct children of pid (lindy-run starts the plant and the controller)."""
    out = {}
    for ent in os.listdir("/proc"):
        if not ent.isdigit():
            continue
        try:
            with open(f"/proc/{ent}/stat") as f:
                st = f.read()
        except OSError:
            continue
        # comm is in parentheses and may hold spaces; the fields after it are space separated
        comm = st[st.index("(") + 1:st.rindex(")")]
        ppid = int(st[st.rindex(")") + 2:].split()[1])
        if ppid == pid:
            out[comm] = int(ent)
    return out


def sample(run, out_dir, period_s):
    """Samples until lindy-run exits; returns the rows [t_s, run_kb, plant_kb, ctl_kb], which
    go to OUT/rss.csv as they are taken (a soak cut short still leaves its curve)."""
    rows, pids = [], {}
    t0 = time.monotonic()
    nxt = t0
    with open(os.path.join(out_dir, "rss.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t_s", "run_kb", "plant_kb", "ctl_kb"])
        while run.poll() is None:
            for comm, pid in children(run.pid).items():
                # /proc's comm is cut at 15 characters: "lindy-plant", "lindy-ctl"
                if comm in ("lindy-plant", "lindy-ctl") and comm not in pids:
                    pids[comm] = pid
            r = [round(time.monotonic() - t0, 3), rss_kb(run.pid),
                 rss_kb(pids["lindy-plant"]) if "lindy-plant" in pids else None,
                 rss_kb(pids["lindy-ctl"]) if "lindy-ctl" in pids else None]
            rows.append(r)
            w.writerow(["" if v is None else v for v in r])
            f.flush()
            nxt += period_s
            time.sleep(max(0.0, nxt - time.monotonic()))
    return rows


def slope_kb_per_min(pts):
    """Least-squares slope of [(t_s, kb)] in KiB per minute, 0 for fewer than 2 points."""
    n = len(pts)
    if n < 2:
        return 0.0
    mt = sum(p[0] for p in pts) / n
    mk = sum(p[1] for p in pts) / n
    sxx = sum((p[0] - mt) ** 2 for p in pts)
    sxy = sum((p[0] - mt) * (p[1] - mk) for p in pts)
    return 60.0 * sxy / sxx if sxx > 0 else 0.0


def rss_summary(rows, col, warmup_s):
    """Start, warm-up, end and max RSS of one process, its growth after the warm-up and the
    slope; only the samples while the process was alive count."""
    pts = [(r[0], r[col]) for r in rows if r[col] is not None]
    if not pts:
        return None
    # the last sample may be taken while the process exits and its memory is being freed
    pts = pts[:-1] if len(pts) > 2 else pts
    late = [p for p in pts if p[0] >= pts[0][0] + warmup_s] or pts[-1:]
    return {
        "samples": len(pts),
        "start_kb": pts[0][1], "after_warmup_kb": late[0][1], "end_kb": pts[-1][1],
        "max_kb": max(p[1] for p in pts), "min_after_warmup_kb": min(p[1] for p in late),
        "growth_after_warmup_kb": max(p[1] for p in late) - late[0][1],
        "slope_kb_per_min": round(slope_kb_per_min(late), 3),
    }


def recount_late(csv_path, late_gap_us):
    """Late cycles recounted from the telemetry (run.csv wake_us): a cycle's SYNC goes out
    when it wakes, so its interval to the previous one is the period plus the change in
    wake-up lateness; a wake-up later than a whole period moves the controller's time base
    by that lateness (tools/ctl/ctl_clock.c), so the next interval starts from there.
    Returns (late, borderline within 100 us of the threshold, records)."""
    late = border = n = 0
    prev = None
    with open(csv_path) as f:
        for row in csv.DictReader(f):
            n += 1
            w = float(row["wake_us"])
            if prev is not None:
                base = 0.0 if prev > PERIOD_US else prev
                gap = PERIOD_US + w - base
                if gap > late_gap_us:
                    late += 1
                if abs(gap - late_gap_us) <= 100.0:
                    border += 1
            prev = w
    return late, border, n


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default="build/bin", help="folder of lindy-run, lindy-plant, lindy-ctl")
    ap.add_argument("--scenario", default="scenarios/soak-circle.ini")
    ap.add_argument("--out", default="build/soak")
    ap.add_argument("--warmup-s", type=float, default=30.0, help="RSS samples before this are the start-up")
    ap.add_argument("--rss-tol-kb", type=int, default=1024, help="largest growth after the warm-up")
    ap.add_argument("--slope-tol-kb-min", type=float, default=16.0, help="largest RSS slope after the warm-up")
    ap.add_argument("--sample-s", type=float, default=1.0)
    a = ap.parse_args()

    run_dir = os.path.join(a.out, "run")
    os.makedirs(run_dir, exist_ok=True)
    cmd = [os.path.join(a.bin, "lindy-run"), a.scenario, "--realtime", "--out", run_dir, "--no-plots", "--quiet"]
    print("soak: " + " ".join(cmd), flush=True)
    t_start = time.monotonic()
    with open(os.path.join(a.out, "lindy-run.log"), "w") as log:
        run = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT)
        try:
            rows = sample(run, a.out, a.sample_s)
        except KeyboardInterrupt:
            run.send_signal(signal.SIGINT)
            run.wait()
            raise
    wall_s = time.monotonic() - t_start
    rc = run.returncode

    res = {"scenario": a.scenario, "wall_s": round(wall_s, 1), "lindy_run_exit": rc, "rss_samples": len(rows),
           "warmup_s": a.warmup_s, "rss_tol_kb": a.rss_tol_kb, "slope_tol_kb_per_min": a.slope_tol_kb_min}
    checks = {}
    try:
        with open(os.path.join(run_dir, "metrics.json")) as f:
            m = json.load(f)
        with open(os.path.join(run_dir, "ctl.json")) as f:
            c = json.load(f)
    except (OSError, ValueError) as e:
        res["error"] = f"no readable metrics.json/ctl.json: {e}"
        m = c = None

    if m is not None:
        lost = m.get("lost_messages", {})
        res["cycles"] = m.get("cycles")
        res["run_cycles"] = m.get("run_cycles")
        res["final_state"] = m.get("final_state")
        res["lost_messages"] = lost
        res["deadline_misses"] = m.get("deadline_misses")
        late_c = c.get("lateness", {})
        res["lateness"] = late_c
        tel_late, border, records = recount_late(os.path.join(run_dir, "run.csv"), 1e3 * late_c.get("late_gap_ms", 2.5))
        ctl_late = late_c.get("late_cycles_torque", 0) + late_c.get("late_cycles_idle", 0)
        res["late_cycles"] = {"ctl": ctl_late, "recounted_from_telemetry": tel_late, "borderline": border}
        res["telemetry_records"] = records
        checks["gaps"] = (lost.get("telemetry") == 0 and lost.get("ground_truth") == 0 and records == m.get("cycles"))
        checks["late"] = abs(ctl_late - tel_late) <= border
        checks["run"] = rc == 0 and m.get("final_state") == "READY"

    res["rss"] = {}
    flat = True
    for name, col in (("lindy-run", 1), ("lindy-plant", 2), ("lindy-ctl", 3)):
        s = rss_summary(rows, col, a.warmup_s)
        res["rss"][name] = s
        # lindy-run keeps the record it writes at the end: its curve is reported, not checked
        if name != "lindy-run":
            flat = flat and s is not None and s["growth_after_warmup_kb"] <= a.rss_tol_kb \
                and abs(s["slope_kb_per_min"]) <= a.slope_tol_kb_min
    checks["rss"] = flat
    res["checks"] = checks
    res["pass"] = bool(checks) and all(checks.values()) and "error" not in res
    with open(os.path.join(a.out, "soak.json"), "w") as f:
        json.dump(res, f, indent=1)
        f.write("\n")

    for name in ("lindy-plant", "lindy-ctl", "lindy-run"):
        s = res["rss"].get(name)
        if s:
            print(f"soak: {name:11s} RSS start {s['start_kb']} KiB, after warm-up {s['after_warmup_kb']}, "
                  f"end {s['end_kb']}, max {s['max_kb']}, growth {s['growth_after_warmup_kb']}, "
                  f"slope {s['slope_kb_per_min']} KiB/min")
    if m is not None:
        print(f"soak: {res['cycles']} cycles in {res['wall_s']} s, final state {res['final_state']}, "
              f"lost {res['lost_messages']}, late cycles {res['late_cycles']}")
    print(f"soak: checks {checks} -> {'PASS' if res['pass'] else 'FAIL'} ({os.path.join(a.out, 'soak.json')})")
    if m is None or rc not in (0,):
        return 2 if m is None else 1
    return 0 if res["pass"] else 1


if __name__ == "__main__":
    sys.exit(main())
