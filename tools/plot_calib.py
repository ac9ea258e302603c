#!/usr/bin/env python3
"""The residual plot of lindy-calibrate: per calibration pose, the rms of the
contour points' pixel distances to the contours predicted through the
estimated camera, with the poses not reached marked.

    plot_calib.py DIR/calibration.json DIR/residuals.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        print("usage: plot_calib.py CALIBRATION.json OUT.png", file=sys.stderr)
        return 1
    with open(sys.argv[1]) as f:
        c = json.load(f)
    poses = c["per_pose"]
    x = [p["pose"] for p in poses]
    rms = [p["residual_px_rms"] if p["reached"] and p["residual_px_rms"] is not None else 0.0 for p in poses]
    colors = ["tab:blue" if p["reached"] and p["edges"] > 0 else "tab:red" for p in poses]
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].bar(x, rms, color=colors)
    ax[0].axhline(c["residual_px_rms"], color="k", lw=0.8, ls="--", label="all poses")
    ax[0].set_xlabel("pose (red: not reached or no edge)")
    ax[0].set_ylabel("residual rms (px)")
    ax[0].legend()
    ax[0].set_title("per pose")
    edges = [p["edges"] for p in poses]
    ax[1].bar(x, edges, color=colors)
    ax[1].set_xlabel("pose")
    ax[1].set_ylabel("edges used")
    ax[1].set_title("edges per pose")
    fig.suptitle("lindy-calibrate: %.4f deg, %.3f mm from the true camera, %.3f px rms, cond %.3g"
                 % (c["extrinsic_err_rot_deg"], 1e3 * c["extrinsic_err_pos_m"], c["residual_px_rms"], c["condition_number"]))
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
