#!/usr/bin/env python3
"""Thesis Table 3.5 reproduced: the five control spaces of lindy-ctl under the
thesis's four noise cases (3.3.4.2: none, 100 um on the lower-leg joint
centres, +-2 px on the contours, both), on the thesis circle in lockstep.

    tools/table35.py [--observer fused|vision|both] [--out DIR] [--seed N]

Runs build/bin/lindy-run once per cell and prints a Markdown table of the
mean and standard deviation of the position and |theta| tracking errors,
beside the thesis's numbers. Exit status 0 when every run completed."""
import argparse
import json
import os
import subprocess
import sys

BASE = """[scenario]
name = table35-{space}-{case}-{obs}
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

[observer]
fusion = {fusion}
image_sigma_px = {sigma}

[noise]
image_px = {px}
geometry_m = {geo}
"""

CASES = [("none", 0.0, 0.0), ("100um", 0.0, 1e-4), ("2px", 2.0, 0.0), ("100um+2px", 2.0, 1e-4)]
SPACES = ["es", "bs", "lcs", "ee", "joint"]
# Thesis Table 3.5: (xyz mean um, xyz std um, theta mean deg, theta std deg); EE only with both noises.
THESIS = {
    ("es", "none"): (408, 239, 0.23, 0.19), ("bs", "none"): (356, 190, 0.23, 0.16), ("lcs", "none"): (359, 182, 0.23, 0.16),
    ("es", "100um"): (674, 447, 0.32, 0.26), ("bs", "100um"): (652, 385, 0.37, 0.26), ("lcs", "100um"): (553, 269, 0.36, 0.25),
    ("es", "2px"): (553, 428, 0.22, 0.18), ("bs", "2px"): (522, 371, 0.22, 0.16), ("lcs", "2px"): (529, 236, 0.34, 0.23),
    ("es", "100um+2px"): (881, 647, 0.28, 0.23), ("bs", "100um+2px"): (899, 703, 0.29, 0.24),
    ("lcs", "100um+2px"): (560, 264, 0.36, 0.25), ("ee", "100um+2px"): (862, 400, 0.56, 0.38),
}


def run_cell(root, out, space, case, px, geo, obs, seed):
    fusion = "encoders" if obs == "fused" else "none"
    sigma = max(0.3, 0.6 * px)
    text = BASE.format(space=space, case=case, obs=obs, seed=seed, fusion=fusion, sigma=sigma, px=px, geo=geo)
    d = os.path.join(out, f"{space}-{case}-{obs}")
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


def cell_text(m):
    if m is None:
        return "failed"
    t = m["tracking"]
    s = "%.0f ± %.0f µm, %.3f ± %.3f°" % (1e6 * t["pos_err_mean_m"], 1e6 * t["pos_err_std_m"], t["rot_err_mean_deg"],
                                         t["rot_err_std_deg"])
    return s if m["final_state"] == "READY" else s + " (" + m["final_state"] + ")"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--observer", choices=["fused", "vision", "both"], default="both")
    ap.add_argument("--out", default="out/table35")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    obs_list = ["fused", "vision"] if a.observer == "both" else [a.observer]
    failed = 0
    for obs in obs_list:
        print(f"\nObserver: {'vision + encoders' if obs == 'fused' else 'vision only'}\n")
        print("| noise | " + " | ".join(s.upper() for s in SPACES) + " |")
        print("|---" * (len(SPACES) + 1) + "|")
        for case, px, geo in CASES:
            cells = []
            for sp in SPACES:
                rc, m = run_cell(root, a.out, sp, case, px, geo, obs, a.seed)
                failed += rc != 0
                txt = cell_text(m)
                th = THESIS.get((sp, case))
                if th:
                    txt += " (thesis %d ± %d µm, %.2f ± %.2f°)" % th
                cells.append(txt)
                print(f"  {obs} {case} {sp}: {txt}", file=sys.stderr)
            print(f"| {case} | " + " | ".join(cells) + " |")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
