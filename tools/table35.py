#!/usr/bin/env python3
"""Thesis Table 3.5 reproduced: the five control spaces of lindy-ctl under the
thesis's four noise cases (3.3.4.2: none, 100 um on the lower-leg joint
centres, +-2 px on the contours, both), on the thesis circle in lockstep.

    tools/table35.py [--observer fused|vision|both] [--out DIR] [--seeds N,N,...]
                     [--spaces es,es-est,...] [--cases none,100um,...] [--jobs N]
                     [--acquisition sequential|simultaneous]
    tools/table35.py --scenario SPACE CASE fused|vision SEED ACQUISITION   (one cell's scenario)

Runs build/bin/lindy-run once per cell and seed and prints a Markdown table of
the mean and standard deviation of the position and |theta| tracking errors,
averaged over the seeds (with the range of the seeds' means when there are
several), beside the thesis's numbers. "es" is ES-CTC on the measured edges,
"es-est" the same law on the observer's edges ([controller] es_edges).
Exit status 0 when every run completed."""
import argparse
import concurrent.futures
import json
import os
import subprocess
import sys

BASE = """[scenario]
name = table35-{space}-{case}-{obs}-{acq}
robot = quattro
duration_s = 2.4
seed = {seed}

[trajectory]
type = circle
size_m = 0.2
planes = xy xz yz
peak_speed_mps = 2.0
peak_accel_mps2 = 39.24

[controller]
space = {space}
{extra}
[observer]
fusion = {fusion}
image_sigma_px = {sigma}
acquisition = {acq}

[noise]
image_px = {px}
geometry_m = {geo}
"""

CASES = [("none", 0.0, 0.0), ("100um", 0.0, 1e-4), ("2px", 2.0, 0.0), ("100um+2px", 2.0, 1e-4)]
SPACES = ["es", "es-est", "bs", "lcs", "ee", "joint"]
# The scenario's space and extra [controller] keys of each column.
COLUMN = {"es": ("es", "es_edges = measured\n"), "es-est": ("es", "es_edges = estimate\n")}
# Thesis Table 3.5: (xyz mean um, xyz std um, theta mean deg, theta std deg); EE only with both noises.
THESIS = {
    ("es", "none"): (408, 239, 0.23, 0.19), ("bs", "none"): (356, 190, 0.23, 0.16), ("lcs", "none"): (359, 182, 0.23, 0.16),
    ("es", "100um"): (674, 447, 0.32, 0.26), ("bs", "100um"): (652, 385, 0.37, 0.26), ("lcs", "100um"): (553, 269, 0.36, 0.25),
    ("es", "2px"): (553, 428, 0.22, 0.18), ("bs", "2px"): (522, 371, 0.22, 0.16), ("lcs", "2px"): (529, 236, 0.34, 0.23),
    ("es", "100um+2px"): (881, 647, 0.28, 0.23), ("bs", "100um+2px"): (899, 703, 0.29, 0.24),
    ("lcs", "100um+2px"): (560, 264, 0.36, 0.25), ("ee", "100um+2px"): (862, 400, 0.56, 0.38),
}
THESIS.update({("es-est", c): v for (sp, c), v in list(THESIS.items()) if sp == "es"})


def scenario_text(space, case, obs, seed, acq):
    """The scenario of one cell: space (SPACES), case (CASES' name), obs (fused or vision), acq."""
    px, geo = next((p, g) for c, p, g in CASES if c == case)
    fusion = "encoders" if obs == "fused" else "none"
    sigma = max(0.3, 0.6 * px)
    sp, extra = COLUMN.get(space, (space, ""))
    text = BASE.format(space=sp, extra=extra, case=case, obs=obs, seed=seed, fusion=fusion, sigma=sigma, px=px, geo=geo,
                       acq=acq)
    return text.replace("name = table35-" + sp, "name = table35-" + space, 1)


def run_cell(root, out, space, case, obs, seed, acq):
    text = scenario_text(space, case, obs, seed, acq)
    d = os.path.join(out, f"{space}-{case}-{obs}-{acq}-s{seed}")
    os.makedirs(d, exist_ok=True)
    ini = os.path.join(d, "scenario.ini")
    with open(ini, "w") as f:
        f.write(text)
    rc = subprocess.run([os.path.join(root, "build/bin/lindy-run"), ini, "--bus", "loopback", "--out", d, "--quiet",
                         "--no-plots"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL).returncode
    try:
        m = json.load(open(os.path.join(d, "metrics.json")))
    except (OSError, ValueError):
        return rc, None
    return rc, m


def cell_text(ms):
    """The cell of one space and case: the seeds' mean of the mean and of the std; the range of
    the seeds' means; the runs that did not end READY, with their state and stop time."""
    got = [m for m in ms if m is not None]
    if not got:
        return "failed"
    bad = [m for m in got if m["final_state"] != "READY"]
    stops = ""
    if bad:
        faults = [m["faults"][0] for m in bad if m.get("faults")]
        stops = " [%d/%d %s: %s at %s s, after %s RUN cycles]" % (
            len(bad), len(ms), "/".join(sorted({m["final_state"] for m in bad})),
            "/".join(sorted({f["kind"] for f in faults})) or "?", ", ".join("%.2f" % f["t_s"] for f in faults),
            ", ".join(str(m.get("controller", {}).get("run_cycles", "?")) for m in bad))
    # the errors of RUN only: a run stopped before it has none
    ok = [m for m in got if m.get("controller", {}).get("run_cycles", 1) > 0 and m["final_state"] == "READY"] or \
         [m for m in got if m.get("controller", {}).get("run_cycles", 1) > 0]
    if not ok:
        return "no RUN" + stops
    keys = ("pos_err_mean_m", "pos_err_std_m", "rot_err_mean_deg", "rot_err_std_deg")
    avg = [sum(m["tracking"][k] for m in ok) / len(ok) for k in keys]
    s = "%.0f ± %.0f µm, %.3f ± %.3f°" % (1e6 * avg[0], 1e6 * avg[1], avg[2], avg[3])
    if len(ok) > 1:
        pm = [1e6 * m["tracking"]["pos_err_mean_m"] for m in ok]
        s += " (seeds %.0f–%.0f µm)" % (min(pm), max(pm))
    if any(m["final_state"] != "READY" for m in ok):
        s += " (until the stop)"
    if len(got) < len(ms):
        s += " [%d runs without metrics]" % (len(ms) - len(got))
    return s + stops


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--observer", choices=["fused", "vision", "both"], default="both")
    ap.add_argument("--out", default="out/table35")
    ap.add_argument("--seed", type=int, default=None, help="one seed (the same as --seeds N)")
    ap.add_argument("--seeds", default="1", help="comma-separated seeds, averaged per cell")
    ap.add_argument("--spaces", default=",".join(SPACES))
    ap.add_argument("--cases", default=",".join(c[0] for c in CASES))
    ap.add_argument("--jobs", type=int, default=1, help="runs at a time")
    ap.add_argument("--acquisition", choices=["sequential", "simultaneous"], default="sequential",
                    help="[observer] acquisition of every run")
    a = ap.parse_args()
    seeds = [a.seed] if a.seed is not None else [int(x) for x in a.seeds.split(",")]
    spaces = [x for x in a.spaces.split(",") if x]
    if any(x not in SPACES for x in spaces):
        ap.error("--spaces: known %s" % ", ".join(SPACES))
    cases = [c for c in CASES if c[0] in a.cases.split(",")]
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    obs_list = ["fused", "vision"] if a.observer == "both" else [a.observer]
    failed = 0
    pool = concurrent.futures.ThreadPoolExecutor(max(1, a.jobs))
    for obs in obs_list:
        print(f"\nObserver: {'vision + encoders' if obs == 'fused' else 'vision only'}, {a.acquisition} acquisition\n")
        print("| noise | " + " | ".join(s.upper() for s in spaces) + " |")
        print("|---" * (len(spaces) + 1) + "|")
        for case, _, _ in cases:
            cells = []
            for sp in spaces:
                runs = list(pool.map(lambda sd: run_cell(root, a.out, sp, case, obs, sd, a.acquisition), seeds))
                failed += sum(rc != 0 for rc, _ in runs)
                txt = cell_text([m for _, m in runs])
                th = THESIS.get((sp, case))
                if th:
                    txt += " (thesis %d ± %d µm, %.2f ± %.2f°)" % th
                cells.append(txt)
                print(f"  {obs} {case} {sp}: {txt}", file=sys.stderr)
            print(f"| {case} | " + " | ".join(cells) + " |")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    if len(sys.argv) == 7 and sys.argv[1] == "--scenario":
        # tools/table35.py --scenario SPACE CASE OBSERVER SEED ACQUISITION: one cell's scenario on stdout
        sys.stdout.write(scenario_text(sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5]), sys.argv[6]))
        sys.exit(0)
    sys.exit(main())
