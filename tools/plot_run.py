#!/usr/bin/env python3
"""Plots of a lindy-run: DIR/run.csv -> DIR/path3d.png (performed vs reference
path, thesis Figs 3.11 and 3.24-3.26), DIR/errors.png (tracking errors vs
time), DIR/torques.png, DIR/jitter.png (wake-up latency histogram) and
DIR/roi_pred.png (ROI prediction error, Fig 4.15). The tracking errors' title
carries what metrics.json says the run rode through (events) and refused
(rejected messages), and the events are shaded on its time axis."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RUN = 3  # lindy_sm_state_t RUN


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_run: {path}: no cycles")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def record(d):
    """metrics.json's events and rejected counts ({} and [] when it cannot be read)."""
    try:
        with open(os.path.join(d, "metrics.json")) as f:
            m = json.load(f)
        return m.get("events") or [], m.get("rejected") or {}
    except (OSError, ValueError):
        return [], {}


def record_line(events, rejected):
    """One line: events by kind (episodes, total count), rejected messages by channel."""
    kinds = {}
    for e in events:
        n, c = kinds.get(e["kind"], (0, 0))
        kinds[e["kind"]] = (n + 1, c + e["count"])
    ev = ", ".join(f"{k} x{n} ({c})" for k, (n, c) in kinds.items()) or "none"
    rj = ", ".join(f"{ch.replace('LINDY_', '')} {sum(r.values())}" for ch, r in rejected.items()) or "none"
    return f"events: {ev}; rejected: {rj}"


def save(fig, d, name):
    fig.tight_layout()
    fig.savefig(os.path.join(d, name), dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: plot_run.py DIR")
    d = sys.argv[1]
    s = load(os.path.join(d, "run.csv"))
    t = s["t_s"] - s["t_s"][0]
    run = s["state"] == RUN
    if not run.any():
        run = np.ones_like(t, dtype=bool)

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(s["x_ref"][run], s["y_ref"][run], s["z_ref"][run], "r-", lw=1.2, label="reference")
    ax.plot(s["x"][run], s["y"][run], s["z"][run], "k--", lw=1, label="performed (plant)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend()
    ax.set_title("End-effector path")
    save(fig, d, "path3d.png")

    e = np.sqrt((s["x"] - s["x_ref"]) ** 2 + (s["y"] - s["y_ref"]) ** 2 + (s["z"] - s["z_ref"]) ** 2)
    fig, axs = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axs[0].plot(t[run], 1e6 * e[run], "k-", lw=0.8)
    axs[0].set_ylabel("position error (um)")
    axs[1].plot(t[run], np.degrees(np.abs(s["th"] - s["th_ref"]))[run], "k-", lw=0.8)
    axs[1].set_ylabel("|theta error| (deg)")
    axs[1].set_xlabel("t (s)")
    events, rejected = record(d)
    for e in events:
        for ax in axs:
            ax.axvspan(e["start_s"] - s["t_s"][0], e["end_s"] - s["t_s"][0], color="tab:orange", alpha=0.25, lw=0)
    axs[0].set_title("Tracking errors (plant truth against reference)\n" + record_line(events, rejected), fontsize=9)
    save(fig, d, "errors.png")

    fig, ax = plt.subplots(figsize=(8, 4))
    for i in range(4):
        ax.plot(t, s[f"tau{i + 1}"], lw=0.8, label=f"motor {i + 1}")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint torque (Nm)")
    ax.legend(ncol=4)
    ax.set_title("Commanded torques")
    save(fig, d, "torques.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    w = s["wake_us"][s["state"] >= 2]
    ax.hist(w if w.size else [0.0], bins=60, color="0.3")
    ax.set_yscale("log")
    ax.set_xlabel("wake-up latency (us)")
    ax.set_ylabel("cycles")
    ax.set_title("Wake jitter (0 in lockstep)")
    save(fig, d, "jitter.png")

    fig, ax = plt.subplots(figsize=(8, 3.5))
    p = s["pred_err_px"]
    ok = p >= 0
    ax.plot(t[ok], p[ok], "k.", ms=2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("ROI prediction error (px)")
    ax.set_title("ROI prediction error")
    save(fig, d, "roi_pred.png")


if __name__ == "__main__":
    main()
