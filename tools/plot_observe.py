#!/usr/bin/env python3
"""Plots of a lindy-observe run: DIR/observe.csv (one row per ROI fitted while
the cycle is in RUN, i.e. along the trajectory) -> DIR/path3d.png (thesis
Fig 3.11), DIR/errors.png (Fig 3.13) and DIR/roi_pred.png (Fig 4.15); time
counts from the first ROI of the trajectory."""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_observe: {path}: no samples")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: plot_observe.py DIR")
    d = sys.argv[1]
    s = load(os.path.join(d, "observe.csv"))
    t = s["t_s"] - s["t_s"][0]

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(s["tx"], s["ty"], s["tz"], "k-", lw=1.5, label="true (plant)")
    ax.plot(s["x"], s["y"], s["z"], "r--", lw=1, label="estimated")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend()
    ax.set_title("End-effector path")
    fig.savefig(os.path.join(d, "path3d.png"), dpi=110)
    plt.close(fig)

    fig, axs = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for k, lab in zip("xyz", ("x", "y", "z")):
        axs[0].plot(t, 1e3 * (s[k] - s["t" + k]), label=lab)
        axs[2].plot(t, s["v" + k] - s["tv" + k], label=lab)
    axs[1].plot(t, s["th"] - s["tth"], "m")
    axs[3].plot(t, s["w"] - s["tw"], "m")
    axs[0].set_ylabel("position error (mm)")
    axs[1].set_ylabel("theta error (rad)")
    axs[2].set_ylabel("velocity error (m/s)")
    axs[3].set_ylabel("theta rate error (rad/s)")
    axs[0].legend(ncol=3)
    axs[2].legend(ncol=3)
    axs[3].set_xlabel("time along the trajectory (s)")
    for a in axs:
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "errors.png"), dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(8, 3.5))
    ok = s["pred_err_px"] >= 0
    for leg in range(4):
        m = ok & (s["leg"] == leg)
        ax.plot(t[m], s["pred_err_px"][m], ".", ms=3, label=f"leg {leg + 1}")
    lost = s["sides"] == 0
    if lost.any():
        ax.plot(t[lost], np.zeros(lost.sum()), "kx", label="no contour")
    ax.set_xlabel("time along the trajectory (s)")
    ax.set_ylabel("ROI prediction error (px)")
    ax.legend(ncol=5, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "roi_pred.png"), dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
