#!/usr/bin/env python3
"""Plots of a lindy-run: DIR/run.csv -> DIR/path3d.png (performed vs reference
path, thesis Figs 3.11 and 3.24-3.26), DIR/errors.png (tracking errors vs
time, the RUN phase), DIR/torques.png (the states shaded), DIR/jitter.png
(real time: the wake-up latency histogram; lockstep, where the controller
never waits on a clock: the cycle's compute time per stage) and
DIR/roi_pred.png (ROI prediction error, Fig 4.15). Every title names the
scenario, seed and mode (metrics.json). The tracking errors' title carries
what metrics.json says the run rode through (events) and refused (rejected
messages), and the events are shaded on its time axis."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

RUN = 3  # lindy_sm_state_t RUN


TEXT_COLUMNS = ("state_name",)
STATE_COLOURS = {"BOOT": "0.9", "INIT": "0.85", "READY": "tab:blue", "RUN": "tab:green", "STOPPING": "tab:orange",
                 "SAFE": "tab:red", "FAULT": "black"}


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit(f"plot_run: {path}: no cycles")
    d = {k: np.array([float(r[k]) for r in rows]) for k in rows[0] if k not in TEXT_COLUMNS}
    d["state_name"] = [r["state_name"] for r in rows]
    return d


def metrics(d):
    """metrics.json ({} when it cannot be read)."""
    try:
        with open(os.path.join(d, "metrics.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def record(m):
    """metrics.json's events and rejected counts."""
    return m.get("events") or [], m.get("rejected") or {}


def run_line(m):
    """The run every title names: scenario, seed, mode."""
    return "%s, seed %s, %s" % (m.get("scenario", "?"), m.get("seed", "?"), m.get("mode", "?"))


def shade_states(ax, t, names):
    """The state machine's states as bands on a time axis, each named once in the legend."""
    seen = set()
    start = 0
    for k in range(1, len(names) + 1):
        if k < len(names) and names[k] == names[start]:
            continue
        n = names[start]
        ax.axvspan(t[start], t[k - 1], color=STATE_COLOURS.get(n, "0.5"), alpha=0.12, lw=0,
                   label=None if n in seen else n)
        seen.add(n)
        start = k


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
    m = metrics(d)
    who = run_line(m)
    t = s["t_s"] - s["t_s"][0]
    run = s["state"] == RUN
    if not run.any():
        run = np.ones_like(t, dtype=bool)

    fig = plt.figure(figsize=(7, 6))
    ax = fig.add_subplot(projection="3d")
    ax.plot(s["x_ref_m"][run], s["y_ref_m"][run], s["z_ref_m"][run], "r-", lw=1.2, label="reference")
    ax.plot(s["x_m"][run], s["y_m"][run], s["z_m"][run], "k--", lw=1, label="performed (plant)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.legend()
    ax.set_title("End-effector path, RUN phase\n" + who, fontsize=9)
    save(fig, d, "path3d.png")

    e = np.sqrt((s["x_m"] - s["x_ref_m"]) ** 2 + (s["y_m"] - s["y_ref_m"]) ** 2 + (s["z_m"] - s["z_ref_m"]) ** 2)
    fig, axs = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    axs[0].plot(t[run], 1e6 * e[run], "k-", lw=0.8)
    axs[0].set_ylabel("position error (um)")
    axs[1].plot(t[run], np.degrees(np.abs(s["th_rad"] - s["th_ref_rad"]))[run], "k-", lw=0.8)
    axs[1].set_ylabel("|theta error| (deg)")
    axs[1].set_xlabel("t (s)")
    events, rejected = record(m)
    for e in events:
        for ax in axs:
            ax.axvspan(e["start_s"] - s["t_s"][0], e["end_s"] - s["t_s"][0], color="tab:orange", alpha=0.25, lw=0)
    axs[0].set_title("Tracking errors (plant truth against reference), RUN phase\n%s\n%s" % (
        who, record_line(events, rejected)), fontsize=9)
    save(fig, d, "errors.png")

    fig, ax = plt.subplots(figsize=(8, 4))
    for i in range(4):
        ax.plot(t, s[f"tau{i + 1}_nm"], lw=0.8, label=f"motor {i + 1}")
    shade_states(ax, t, s["state_name"])
    ax.set_xlabel("t (s)")
    ax.set_ylabel("joint torque (Nm)")
    ax.legend(ncol=5, fontsize=7)
    ax.set_title("Commanded torques, every state\n" + who, fontsize=9)
    save(fig, d, "torques.png")

    fig, ax = plt.subplots(figsize=(7, 4))
    live = s["state"] >= 2
    if m.get("mode") == "realtime":
        w = s["wake_us"][live]
        ax.hist(w if w.size else [0.0], bins=60, color="0.3")
        ax.set_xlabel("wake-up latency (us)")
        ax.set_title("Wake jitter, READY onwards\n" + who, fontsize=9)
    else:
        # lockstep: no clock to wait on, so the cycle's own compute per stage is what varies
        for col, lab in (("edgefit_us", "edge fit"), ("vvs_us", "observer"), ("ctc_us", "control law"),
                         ("core_us", "all three")):
            v = s[col][live]
            ax.hist(v if v.size else [0.0], bins=60, histtype="step", lw=1.2, label=lab)
        ax.set_xlabel("compute per cycle (us)")
        ax.legend()
        ax.set_title("Compute per stage, READY onwards (lockstep: no wake jitter)\n" + who, fontsize=9)
    ax.set_yscale("log")
    ax.set_ylabel("cycles")
    save(fig, d, "jitter.png")

    fig, ax = plt.subplots(figsize=(8, 3.5))
    p = s["pred_err_px"]
    ok = p >= 0
    ax.plot(t[ok], p[ok], "k.", ms=2)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("ROI prediction error (px)")
    ax.set_title("ROI prediction error, every state\n" + who, fontsize=9)
    save(fig, d, "roi_pred.png")


if __name__ == "__main__":
    main()
