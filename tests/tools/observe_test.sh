#!/usr/bin/env bash
# lindy-observe on the shipped thesis scenarios, in closed loop over the ROIs:
# each run's metrics.json is held against thresholds a little looser than the
# observer goals (README, "Vision state observer"), and bad scenario files
# must be refused with the file and line named.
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

# Vision only, no noise (thesis Table 3.3 case); the goals are 2 mm, 0.01 rad, 0.04 m/s, 2 px.
check halfcircle scenarios/observe-halfcircle.ini \
  'o["pos_rmse_m"] < 0.5e-3 and o["pos_hausdorff_m"] < 1.2e-3 and o["rot_rmse_rad"] < 0.012 and o["vel_rmse_mps"] < 0.05 and m["roi_pred_err_px_max"] < 2 and m["tracking_losses"] == 0 and m["rois"] >= 790 and not o["diverged"] and o["roi_schedule"] == "alternate"'
# The thesis's schedule (one rod, mid-span) on the same run: the alternating
# schedule must beat it clearly on position (0.20 mm against 0.93 mm measured).
check halfcircle-fixed scenarios/observe-halfcircle.ini \
  'o["roi_schedule"] == "fixed" and m["tracking_losses"] == 0' --no-plots --set observer.roi_schedule=fixed
if "$PY" - "$OUT/halfcircle/metrics.json" "$OUT/halfcircle-fixed/metrics.json" <<'PYEOF'
import json, sys
a, f = (json.load(open(p))["observer"]["pos_rmse_m"] for p in sys.argv[1:3])
print("    alternate %.3f mm, fixed %.3f mm" % (1e3 * a, 1e3 * f))
sys.exit(0 if a < 0.5 * f else 1)
PYEOF
then echo "ok   observe schedule"; pass=$((pass + 1)); else echo "FAIL observe schedule: alternate not < 0.5 x fixed"; fail=$((fail + 1)); fi
# Vision only, +-1 px image noise (the observer issue's goal case): 2 mm, 0.01 rad, 0.04 m/s, 2 px.
check halfcircle-px scenarios/observe-halfcircle-px.ini \
  'o["pos_rmse_m"] < 2.5e-3 and o["rot_rmse_rad"] < 0.012 and o["vel_rmse_mps"] < 0.05 and m["roi_pred_err_px_max"] < 2 and m["tracking_losses"] == 0 and not o["diverged"]' --no-plots
# Encoders fused, 100 um plant geometry error, +-1 px: the goal is 0.3 mm.
check fused scenarios/observe-halfcircle-fused.ini \
  'o["pos_rmse_m"] < 0.35e-3 and m["tracking_losses"] == 0 and o["fusion"] == "encoders"'
# The thesis square with 48 x 48 ROIs.
check square scenarios/observe-square.ini \
  'o["pos_rmse_m"] < 1e-3 and m["roi_pred_err_px_max"] < 2 and m["tracking_losses"] == 0'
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
for b in bad1:3:bogus bad2:2:evolution bad3:2:window bad4:3:roi_schedule; do
    f=${b%%:*}; rest=${b#*:}; line=${rest%%:*}; key=${rest#*:}
    msg=$("$BIN" "$OUT/$f.ini" --out "$OUT/$f" 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q "$f.ini:$line:" <<<"$msg" && grep -q "$key" <<<"$msg"; then pass=$((pass + 1))
    else echo "FAIL observe $f: rc $rc, message: $msg"; fail=$((fail + 1)); fi
done
if "$BIN" scenarios/observe-square.ini --set observer.window=zero --out "$OUT/x" >/dev/null 2>&1; then
    echo "FAIL observe --set with a bad value accepted"; fail=$((fail + 1)); else pass=$((pass + 1)); fi
echo "observe: $pass passed, $fail failed"
[ $fail -eq 0 ]
