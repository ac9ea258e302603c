#!/usr/bin/env python3
"""Wake-up jitter of lindy-ctl beside cyclictest (rt-tests), side by side.

    tools/lindy_jitter.py [SCENARIO.ini] [--out DIR] [--duration S]

Runs `lindy-run SCENARIO --realtime` and, at the same time, `cyclictest` with
one thread at the same period (2 ms), the same priority (SCHED_FIFO 80) and
for the same duration. Prints both wake-up latency distributions (p50, p99,
p99.9, max, in us) and the ratio of the p99s, and writes DIR/jitter.json.
The machine's own latency is what cyclictest measures; the ratio says what
lindy's cycle adds to it. Exit status 0 when both ran, 2 otherwise."""
import argparse
import csv
import json
import os
import subprocess
import sys


def quantiles(v):
    v = sorted(v)
    if not v:
        return {"n": 0}
    q = lambda p: v[min(len(v) - 1, max(0, int(p * len(v) + 0.999999) - 1))]
    return {"n": len(v), "p50": q(0.5), "p99": q(0.99), "p999": q(0.999), "max": v[-1]}


def cyclictest_hist(path):
    """cyclictest --histfile: 'latency_us count' lines, comments with '#'."""
    lat = []
    with open(path) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            parts = line.split()
            us, n = int(parts[0]), int(parts[1])
            lat.extend([float(us)] * n)
    return lat


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=os.path.join(root, "scenarios/demo-circle.ini"))
    ap.add_argument("--out", default="out/jitter")
    ap.add_argument("--duration", type=float, default=None, help="seconds (default: the scenario's run, about 11 s)")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    run = subprocess.Popen([os.path.join(root, "build/bin/lindy-run"), a.scenario, "--realtime", "--out", a.out,
                            "--quiet", "--no-plots"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    dur = a.duration if a.duration else 11.0
    hist = os.path.join(a.out, "cyclictest.hist")
    try:
        ct = subprocess.run(["cyclictest", "-t1", "-p80", "-i2000", "-D%ds" % int(round(dur)), "-q", "-m",
                             "-h5000", "--histfile=" + hist], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    except FileNotFoundError:
        run.kill()
        print("lindy-jitter: cyclictest not found (make deps installs rt-tests)", file=sys.stderr)
        return 2
    err = run.communicate()[1]
    if ct.returncode != 0:
        print("lindy-jitter: cyclictest failed: " + ct.stderr.strip(), file=sys.stderr)
        return 2
    rows = list(csv.DictReader(open(os.path.join(a.out, "run.csv"))))
    ours = [float(r["wake_us"]) for r in rows if int(r["state"]) >= 2]
    theirs = cyclictest_hist(hist)
    qo, qc = quantiles(ours), quantiles(theirs)
    ratio = qo["p99"] / qc["p99"] if qc.get("p99") else float("inf")
    res = {"period_us": 2000, "duration_s": dur, "lindy": qo, "cyclictest": qc, "p99_ratio": ratio,
           "lindy_run_exit": run.returncode}
    json.dump(res, open(os.path.join(a.out, "jitter.json"), "w"), indent=1)
    print("wake-up latency, us        n      p50      p99    p99.9      max")
    for name, q in (("lindy-ctl", qo), ("cyclictest", qc)):
        if q["n"]:
            print("  %-12s %8d %8.1f %8.1f %8.1f %8.1f" % (name, q["n"], q["p50"], q["p99"], q["p999"], q["max"]))
    print("  p99 ratio lindy / cyclictest: %.2f (goal <= 1.5)" % ratio)
    if run.returncode != 0:
        print("lindy-jitter: lindy-run exited %d: %s" % (run.returncode, err.strip()[-300:]), file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
