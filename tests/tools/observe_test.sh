#!/usr/bin/env bash
# lindy-observe on the shipped observer scenarios: lindy-ctl's cycle
# (core/cycle) on a plant that plays its reference, closed over the ROIs.
# Each run's metrics.json (the observer block over the RUN state, the ROI
# counts over the run) is held against thresholds set from the runs of
# seeds 1-5 (README, "Vision state observer"): about 1.5 x the worst of the five
# and always below 2 x the value of the scenario's own seed, so that a
# regression that doubles an error fails; they sit below the observer goals
# (2 mm, 0.01 rad, 0.04 m/s, 2 px, no lost window) everywhere. The rotating
# Lissajous is also held to the goals themselves on seeds 2-5. The scenario's
# [trajectory] must be what the plant plays (two square sizes, two paths),
# waypoints must play, and bad scenario files must be refused with the file
# and line named.
set -u
BIN=build/bin/lindy-observe
OUT=$(mktemp -d /tmp/lindy-observe-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0

check() { # name scenario python-condition [extra args]
    local name=$1 scen=$2 cond=$3; shift 3
    if ! "$BIN" "$scen" --out "$OUT/$name" --quiet "$@" >"$OUT/$name.log" 2>&1; then
        echo "FAIL observe $name: lindy-observe exited non-zero"; sed 's/^/    /' "$OUT/$name.log"; fail=$((fail + 1)); return
    fi
    if "$PY" - "$OUT/$name/metrics.json" "$cond" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
o = m["observer"]
ok = eval(sys.argv[2], {}, {"m": m, "o": o})
print("    %-22s pos %.3f mm (H %.3f)  th %.4f rad  vel %.4f m/s  roi max %.2f px  lost %d" % (
    m["scenario"], 1e3 * o["pos_rmse_m"], 1e3 * o["pos_hausdorff_m"], o["rot_rmse_rad"], o["vel_rmse_mps"],
    m["roi_pred_err_px_max"], m["tracking_losses"]))
sys.exit(0 if ok else 1)
PYEOF
    then echo "ok   observe $name"; pass=$((pass + 1))
    else echo "FAIL observe $name: $cond"; fail=$((fail + 1)); fi
}

# Vision only, no noise (thesis Table 3.3 case). Seeds 1-5: pos 0.093-0.104 mm (H 0.31-0.43), th 0.27-0.31 mrad,
# vel 7.7-7.9 mm/s, ROI 0.09-0.12 px.
check halfcircle scenarios/observe-halfcircle.ini \
  'o["pos_rmse_m"] < 0.155e-3 and o["pos_hausdorff_m"] < 0.62e-3 and o["rot_rmse_rad"] < 0.00047 and o["vel_rmse_mps"] < 0.0115 and m["roi_pred_err_px_max"] < 0.175 and m["tracking_losses"] == 0 and m["rois"] >= 790 and not o["diverged"] and o["roi_schedule"] == "alternate"'
# The thesis's own law (velocity = thesis, const_accel, the rows of 3.24/3.27, Xdot = Xdot_u) on
# the same run, at gain 1 and at gain 0.5 (whose pre-update residual, taken before the cycle's
# motion, exceeds the 3 px monitor at 2 m/s). Seeds 1-5, gain 1: pos 0.86-1.06 mm (H 2.4-4.7),
# th 5.4-7.1 mrad, vel 0.44-0.51 m/s, ROI 1.5-3.1 px; gain 0.5: pos 2.76-2.81 mm (H 1.69-1.91),
# th 3.4 mrad, vel 0.214-0.220 m/s. Before the rows were the thesis's it left the workspace.
check halfcircle-thesis scenarios/observe-halfcircle.ini \
  'o["variant"] == "thesis" and o["pos_rmse_m"] < 1.6e-3 and o["pos_hausdorff_m"] < 4.8e-3 and o["rot_rmse_rad"] < 0.0105 and o["vel_rmse_mps"] < 0.77 and m["roi_pred_err_px_max"] < 3.0 and m["tracking_losses"] == 0' \
  --no-plots --set observer.velocity=thesis
check halfcircle-thesis-gain0.5 scenarios/observe-halfcircle.ini \
  'o["variant"] == "thesis" and o["pos_rmse_m"] < 4.2e-3 and o["pos_hausdorff_m"] < 2.9e-3 and o["rot_rmse_rad"] < 0.0051 and o["vel_rmse_mps"] < 0.33 and m["tracking_losses"] == 0' \
  --no-plots --set observer.velocity=thesis --set observer.gain=0.5 --set observer.div_resid_px=1000
# The thesis's schedule (one rod, mid-span) on the same run (0.44 mm): the
# alternating schedule must beat it clearly on position.
check halfcircle-fixed scenarios/observe-halfcircle.ini \
  'o["roi_schedule"] == "fixed" and o["pos_rmse_m"] < 0.66e-3 and m["tracking_losses"] == 0' --no-plots --set observer.roi_schedule=fixed
if "$PY" - "$OUT/halfcircle/metrics.json" "$OUT/halfcircle-fixed/metrics.json" <<'PYEOF'
import json, sys
a, f = (json.load(open(p))["observer"]["pos_rmse_m"] for p in sys.argv[1:3])
print("    alternate %.3f mm, fixed %.3f mm" % (1e3 * a, 1e3 * f))
sys.exit(0 if a < 0.5 * f else 1)
PYEOF
then echo "ok   observe schedule"; pass=$((pass + 1)); else echo "FAIL observe schedule: alternate not < 0.5 x fixed"; fail=$((fail + 1)); fi
# Vision only, +-1 px image noise (the observer issue's goal case). Seeds 1-5: pos 0.51-0.69 mm (H 1.7-2.4),
# th 2.6-3.0 mrad, vel 20-25 mm/s, ROI 0.49-0.57 px.
check halfcircle-px scenarios/observe-halfcircle-px.ini \
  'o["pos_rmse_m"] < 1.0e-3 and o["pos_hausdorff_m"] < 3.4e-3 and o["rot_rmse_rad"] < 0.0045 and o["vel_rmse_mps"] < 0.037 and m["roi_pred_err_px_max"] < 0.84 and m["tracking_losses"] == 0 and not o["diverged"]' --no-plots
# Simultaneous acquisition (every leg's window in one exposure, K = 8 ROIs: two exposures,
# image_sigma_px = 1.5) on the same +-1 px half-circles: the issue's goal, Hausdorff <= 1 mm with
# no window lost, on seeds 1-5 (pos 0.246-0.318 mm, H 0.77-1.00 mm, th 1.2-1.4 mrad, vel 11.6-13.5 mm/s,
# ROI 0.40-0.49 px; 3196 ROIs). The same configuration read sequentially (K = 4) on seeds 1-5: pos
# 0.37-0.49 mm, H 1.02-1.66 mm; on seed 1 simultaneous must stay below 0.85 x its RMSE and Hausdorff.
check halfcircle-px-simultaneous scenarios/observe-halfcircle-px-simultaneous.ini \
  'o["pos_rmse_m"] < 0.45e-3 and o["pos_hausdorff_m"] <= 1.0e-3 and o["rot_rmse_rad"] < 0.0021 and o["vel_rmse_mps"] < 0.02 and m["roi_pred_err_px_max"] < 0.74 and m["tracking_losses"] == 0 and m["rois"] >= 3180 and not o["diverged"] and o["window"] == 8' --no-plots
for s in 2 3 4 5; do
    check halfcircle-px-simultaneous-seed$s scenarios/observe-halfcircle-px-simultaneous.ini \
      'o["pos_hausdorff_m"] <= 1.0e-3 and m["tracking_losses"] == 0 and not o["diverged"]' --no-plots --seed $s
done
check halfcircle-px-simultaneous-as-sequential scenarios/observe-halfcircle-px-simultaneous.ini \
  'o["window"] == 4 and m["rois"] < 810 and m["tracking_losses"] == 0' --no-plots \
  --set observer.acquisition=sequential --set observer.window=4
if "$PY" - "$OUT/halfcircle-px-simultaneous/metrics.json" "$OUT/halfcircle-px-simultaneous-as-sequential/metrics.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(p))["observer"] for p in sys.argv[1:3])
print("    simultaneous %.3f mm (H %.3f), sequential %.3f mm (H %.3f)" % (
    1e3 * a["pos_rmse_m"], 1e3 * a["pos_hausdorff_m"], 1e3 * b["pos_rmse_m"], 1e3 * b["pos_hausdorff_m"]))
sys.exit(0 if a["pos_rmse_m"] < 0.85 * b["pos_rmse_m"] and a["pos_hausdorff_m"] < 0.85 * b["pos_hausdorff_m"] else 1)
PYEOF
then echo "ok   observe acquisition"; pass=$((pass + 1)); else echo "FAIL observe acquisition: simultaneous not < 0.85 x sequential"; fail=$((fail + 1)); fi
# The linear edge observer of Lemma 2 (core/vision/edge_linear.h) on each simultaneous image, beside
# the VVS: no noise, seed 1, 11.3 mm RMSE (48 um max in the unit test's exact edges is not what images
# give: README, "The linear edge observer"); the VVS 0.030 mm on the same images.
check halfcircle-linear scenarios/observe-halfcircle.ini \
  'm["acquisition"] == "simultaneous" and m["linear_edge_observer"]["estimates"] >= 560 and m["linear_edge_observer"]["refused"] == 0 and m["linear_edge_observer"]["pos_rmse_m"] < 22e-3 and o["pos_rmse_m"] < 0.06e-3' \
  --no-plots --set observer.acquisition=simultaneous
# The same goals on a 1:2 Lissajous at 2 m/s with the tool turning +-0.3 rad (up to 2.7 rad/s). Seeds 1-5:
# pos 0.58-0.70 mm (H 1.6-2.0), th 2.7-3.0 mrad, vel 21-24 mm/s, ROI 0.51-0.53 px; 949 ROIs in the 1.9 s.
check lissajous-px scenarios/observe-lissajous-px.ini \
  'o["pos_rmse_m"] < 1.04e-3 and o["pos_hausdorff_m"] < 2.95e-3 and o["rot_rmse_rad"] < 0.0045 and o["vel_rmse_mps"] < 0.036 and m["roi_pred_err_px_max"] < 0.78 and m["tracking_losses"] == 0 and m["rois"] >= 940 and not o["diverged"]' --no-plots
for s in 2 3 4 5; do
    check lissajous-px-seed$s scenarios/observe-lissajous-px.ini \
      'o["pos_rmse_m"] <= 2e-3 and o["rot_rmse_rad"] <= 0.01 and o["vel_rmse_mps"] <= 0.04 and m["roi_pred_err_px_max"] <= 2 and m["tracking_losses"] == 0 and not o["diverged"]' --no-plots --seed $s
done
# Encoders fused, 100 um plant geometry error, +-1 px (the goal is 0.3 mm). Seeds 1-5: pos 0.037-0.040 mm,
# th 0.49-0.56 mrad, vel 6.9-7.7 mm/s, ROI 0.44-0.48 px.
check fused scenarios/observe-halfcircle-fused.ini \
  'o["pos_rmse_m"] < 0.06e-3 and o["rot_rmse_rad"] < 0.00083 and o["vel_rmse_mps"] < 0.0115 and m["roi_pred_err_px_max"] < 0.71 and m["tracking_losses"] == 0 and o["fusion"] == "encoders"'
# The thesis square with 48 x 48 ROIs, the whole square. Seeds 1-5: pos 0.048-0.052 mm, th 0.17-0.18 mrad,
# vel 1.9-2.0 mm/s, ROI 0.030-0.035 px.
check square scenarios/observe-square.ini \
  'o["pos_rmse_m"] < 0.078e-3 and o["rot_rmse_rad"] < 0.00026 and o["vel_rmse_mps"] < 0.003 and m["roi_pred_err_px_max"] < 0.052 and m["tracking_losses"] == 0'
# The scenario's square is the one played: half the side, half the path (the
# plant once played the thesis square whatever size_m said).
check square-half scenarios/observe-square.ini 'm["tracking_losses"] == 0' --no-plots --set trajectory.size_m=0.04
if "$PY" - "$OUT/square/observe.csv" "$OUT/square-half/observe.csv" <<'PYEOF'
import csv, sys
ext = []
for p in sys.argv[1:3]:
    x = [float(r["tx"]) for r in csv.DictReader(open(p))]
    ext.append(max(x) - min(x))
print("    true x extent %.4f m and %.4f m (sides 0.08 m and 0.04 m)" % tuple(ext))
sys.exit(0 if abs(ext[0] - 0.08) < 0.004 and abs(ext[1] - 0.04) < 0.002 else 1)
PYEOF
then echo "ok   observe square size honoured"; pass=$((pass + 1)); else echo "FAIL observe square size: the played squares do not follow size_m"; fail=$((fail + 1)); fi
# Waypoints play too (jerk-limited segments with tool rotation): the 0.37 s path gives 185 estimates in RUN.
printf '[scenario]\nduration_s = 1.2\n[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0; 0.06 0 0 0.2; 0.06 0.05 -0.03 -0.2; 0 0 0 0\npeak_speed_mps = 1.0\npeak_accel_mps2 = 20\n[observer]\nfusion = none\n' >"$OUT/waypoints.ini"
check waypoints "$OUT/waypoints.ini" \
  'o["pos_rmse_m"] <= 2e-3 and o["rot_rmse_rad"] <= 0.01 and m["tracking_losses"] == 0 and o["estimates"] >= 180' --no-plots
# The same run twice gives the same numbers (lockstep, seeded).
"$BIN" scenarios/observe-square.ini --out "$OUT/square2" --quiet --no-plots >/dev/null 2>&1
if cmp -s "$OUT/square/observe.csv" "$OUT/square2/observe.csv"; then echo "ok   observe repeatable"; pass=$((pass + 1))
else echo "FAIL observe repeatable: two runs of the square differ"; fail=$((fail + 1)); fi
# Plots exist and are PNG files.
for p in path3d errors roi_pred; do
    if head -c 8 "$OUT/halfcircle/$p.png" 2>/dev/null | grep -q PNG; then pass=$((pass + 1))
    else echo "FAIL observe plot $p.png missing"; fail=$((fail + 1)); fi
done
# Bad scenario files: refused with exit 1 and the place named.
printf '[observer]\nwindow = 4\nbogus = 1\n' >"$OUT/bad1.ini"
printf '[observer]\nevolution = sideways\n' >"$OUT/bad2.ini"
printf '[observer]\nwindow = 99\n' >"$OUT/bad3.ini"
printf '[observer]\nwindow = 4\nroi_schedule = both\n' >"$OUT/bad4.ini"
printf '[trajectory]\ntype = lissajous\nfreq_ratio = 1 0\n' >"$OUT/bad5.ini"
printf '[observer]\nacquisition = both\n' >"$OUT/bad6.ini"
for b in bad1:3:bogus bad2:2:evolution bad3:2:window bad4:3:roi_schedule bad5:3:freq_ratio bad6:2:acquisition; do
    f=${b%%:*}; rest=${b#*:}; line=${rest%%:*}; key=${rest#*:}
    msg=$("$BIN" "$OUT/$f.ini" --out "$OUT/$f" 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q "$f.ini:$line:" <<<"$msg" && grep -q "$key" <<<"$msg"; then pass=$((pass + 1))
    else echo "FAIL observe $f: rc $rc, message: $msg"; fail=$((fail + 1)); fi
done
# a window shorter than one exposure's four ROIs
msg=$("$BIN" scenarios/observe-halfcircle-px-simultaneous.ini --set observer.window=2 --out "$OUT/x" 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q "window = 2: simultaneous acquisition needs at least 4" <<<"$msg"; then pass=$((pass + 1))
else echo "FAIL observe simultaneous window 2: rc $rc, message: $msg"; fail=$((fail + 1)); fi
if "$BIN" scenarios/observe-square.ini --set observer.window=zero --out "$OUT/x" >/dev/null 2>&1; then
    echo "FAIL observe --set with a bad value accepted"; fail=$((fail + 1)); else pass=$((pass + 1)); fi
echo "observe: $pass passed, $fail failed"
[ $fail -eq 0 ]
