#!/usr/bin/env python3
"""lindy-identify's validation plot: per motor, the torque the plant applied on the
validation motion beside the nominal and the identified models' predictions on the
same (exact) motion, and the identified model's error.

    plot_identify.py VALIDATION.csv IDENTIFY.json OUT.png
"""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 4:
        sys.stderr.write(__doc__)
        return 1
    rows = list(csv.DictReader(open(sys.argv[1])))
    rep = json.load(open(sys.argv[2]))
    if not rows:
        sys.stderr.write("plot_identify.py: no rows in %s\n" % sys.argv[1])
        return 1
    nq = sum(1 for k in rows[0] if k.startswith("tau_exact"))
    t = [float(r["t_s"]) for r in rows]
    v = rep["validation"]
    fig, axes = plt.subplots(nq, 2, figsize=(13, 2.6 * nq), sharex=True, squeeze=False)
    for q in range(nq):
        col = lambda name: [float(r["%s%d" % (name, q + 1)]) for r in rows]  # noqa: E731
        ex, nom, ide = col("tau_exact"), col("pred_nominal"), col("pred_identified")
        a = axes[q][0]
        a.plot(t, ex, "k", lw=1.2, label="plant (applied)")
        a.plot(t, nom, "tab:red", lw=0.8, label="nominal IDM, NRMSE %.4f" % v["nrmse_nominal"][q])
        a.plot(t, ide, "tab:blue", lw=0.8, ls="--", label="identified IDM, NRMSE %.4f" % v["nrmse_identified"][q])
        a.set_ylabel("motor %d (Nm)" % (q + 1))
        a.legend(fontsize=7, loc="upper right")
        b = axes[q][1]
        b.plot(t, [n - e for n, e in zip(nom, ex)], "tab:red", lw=0.7, label="nominal - plant")
        b.plot(t, [i - e for i, e in zip(ide, ex)], "tab:blue", lw=0.7, label="identified - plant")
        b.set_ylabel("error (Nm)")
        b.legend(fontsize=7, loc="upper right")
    axes[-1][0].set_xlabel("t (s) in the validation motion")
    axes[-1][1].set_xlabel("t (s)")
    fig.suptitle("lindy-identify, seed %s: condition number %.4g, validation NRMSE max nominal %.4f, identified %.4f"
                 % (rep["seed"], rep["condition_number"], v["nrmse_nominal_max"], v["nrmse_identified_max"]), fontsize=10)
    fig.tight_layout()
    fig.savefig(sys.argv[3], dpi=90)
    return 0


if __name__ == "__main__":
    sys.exit(main())
