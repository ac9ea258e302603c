#!/usr/bin/env bash
# lindy-calibrate (README "Vision", calibration): the camera-robot
# calibration from the legs' edges through the HIL stack, on a short pose
# set (scenarios/calibrate-short.ini: 8 poses, +-1 px images, the
# controller's camera 1 deg / 5 mm off):
#  - it exits 0 and writes calibration.ini, calibration.json and
#    residuals.png; every pose is reached and measured;
#  - the estimated camera is within 0.05 deg / 0.5 mm of the plant's true
#    one (the issue's goal; measured 0.0053 deg / 0.18 mm), the believed one
#    was 1 deg / 5 mm off, the residual rms is that of the images' noise;
#  - with an occluder crossing the view during a hold, the windows it hides
#    are counted without edges and the camera stays within the bounds;
#  - a drive fault that stops the robot after pose 5: the three poses left
#    are reported not reached and the camera is estimated from the five;
#  - calibration.ini loads in lindy-run --calibration, and a short run with
#    it ends READY with that camera as the controller's;
#  - in lindy-observe --calibration, the +-1 px half-circles that the
#    1 deg / 5 mm camera stops on tracking run to READY, below 1 mm RMSE;
#  - the believed intrinsics exact: [calibration] intrinsics = auto keeps
#    them; off by 2 % focal, 10 px principal point, 0.02 k1: auto refines
#    them, they come back within 3.3 px, 0.65 px, 2.2e-3, and the half-circles run
#    READY through the result;
#  - bad input exits 1 with a clear message: too few poses ([calibration]
#    poses = 2), a degenerate pose set (every candidate the same pose), an
#    unknown [calibration] key, a missing scenario, lindy-run and
#    lindy-observe --calibration naming a missing file, and lindy-calibrate
#    without --out.
set -u
BIN=build/bin/lindy-calibrate
RUN=build/bin/lindy-run
OBS=build/bin/lindy-observe
OUT=$(mktemp -d /tmp/lindy-calibrate-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   calibrate $1"; pass=$((pass + 1)); }
ko() { echo "FAIL calibrate $1"; fail=$((fail + 1)); }

if "$BIN" scenarios/calibrate-short.ini --out "$OUT/cal" >"$OUT/cal.log" 2>&1; then
    ok "short pose set: exit 0"
else
    ko "short pose set: exit non-zero"; sed 's/^/    /' "$OUT/cal.log"
fi
for f in calibration.ini calibration.json residuals.png; do
    if [ -s "$OUT/cal/$f" ]; then ok "writes $f"; else ko "no $f"; fi
done

# check NAME PYTHON-CONDITION: the condition on c (calibration.json)
check() {
    if "$PY" - "$OUT/cal/calibration.json" "$2" <<'PYEOF'
import json, math, sys
c = json.load(open(sys.argv[1]))
sys.exit(0 if eval(sys.argv[2], {"math": math, "c": c}) else 1)
PYEOF
    then ok "$1"; else ko "$1: $2"; fi
}
[ -s "$OUT/cal/calibration.json" ] && "$PY" - "$OUT/cal/calibration.json" <<'PYEOF'
import json, sys
c = json.load(open(sys.argv[1]))
print("    %d poses, %d edges, cond %.4g: camera %.5f deg %.4f mm off (believed %.3f deg %.2f mm, linear %.3f deg %.2f mm), "
      "residual %.3f px rms, %d outliers of %d" % (c["poses"], c["images"]["edges"], c["condition_number"],
      c["extrinsic_err_rot_deg"], 1e3 * c["extrinsic_err_pos_m"], c["believed"]["err_rot_deg"], 1e3 * c["believed"]["err_pos_m"],
      c["linear"]["err_rot_deg"], 1e3 * c["linear"]["err_pos_m"], c["residual_px_rms"], c["outliers"], c["residuals"]))
PYEOF
check "the camera within 0.05 deg" 'c["extrinsic_err_rot_deg"] < 0.05'
check "the camera within 0.5 mm" 'c["extrinsic_err_pos_m"] < 0.0005'
check "the believed camera was 1 deg / 5 mm off" 'abs(c["believed"]["err_rot_deg"] - 1) < 1e-6 and abs(c["believed"]["err_pos_m"] - 0.005) < 1e-9'
check "8 poses taken, none unreached" 'c["poses"] == 8 and c["poses_unreached"] == 0 and c["poses_without_edges"] == 0 and len(c["per_pose"]) == 8'
check "every pose has edges and residuals" 'all(p["reached"] and p["edges"] >= 12 and p["residual_px_rms"] < 0.8 for p in c["per_pose"])'
check "residual rms that of +-1 px noise (0.58)" '0.4 < c["residual_px_rms"] < 0.7'
check "condition number reported, finite" 'math.isfinite(c["condition_number"]) and 1 < c["condition_number"] < 1e4'
# the believed intrinsics are exact here: intrinsics = auto leaves them (measured 1.1-3.1 standard deviations over
# seeds 1-10, the bar 5), so the camera keeps them exactly
check "intrinsics = auto: exact intrinsics kept" 'c["intrinsics"]["mode"] == "auto" and c["intrinsics"]["refined"] == "none" and 0 < c["intrinsics"]["auto_sigmas"] < 5 and c["intrinsics"]["err_focal_px"] == 0 and c["intrinsics"]["err_k1"] == 0'

# believed intrinsics off too (focal 2 %, principal point 10 px, k1 0.02): auto refines them and they come back
# (seed 1, the bounds twice what it gave: focal 1.69 px, principal point 0.34 px, k1 1.1e-3, 50 standard deviations;
# seeds 1-10 gave 0.15-2.4 px, 0.08-0.77 px, 2e-4-1.9e-3); through that camera the half-circles run READY, 0.644 mm
# (through the uncalibrated one: SAFE, 7-11 mm)
{ cat scenarios/calibrate-short.ini; printf 'calib_focal_frac = 0.02\ncalib_center_px = 10\ncalib_k1 = 0.02\n'; } >"$OUT/intr.ini"
if "$BIN" "$OUT/intr.ini" --out "$OUT/intr" --quiet >"$OUT/intr.log" 2>&1 &&
    "$OBS" scenarios/observe-halfcircle-px.ini --out "$OUT/obsi" --no-plots --quiet --calibration "$OUT/intr/calibration.ini" \
        >"$OUT/obsi.log" 2>&1; [ -s "$OUT/obsi/metrics.json" ] && "$PY" - "$OUT/intr/calibration.json" "$OUT/obsi/metrics.json" <<'PYEOF'
import json, sys
c, m = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
i = c["intrinsics"]
print("    intrinsics off: believed focal %.2f px, centre %.2f px, k1 %.3g off; refined (%s, %.1f sigmas) %.3f px, %.3f px, %.2e; "
      "mounting %.4f deg %.3f mm; half-circles %s, pos RMSE %.3f mm" % (i["believed_err_focal_px"], i["believed_err_center_px"],
      i["believed_err_k1"], i["refined"], i["auto_sigmas"], i["err_focal_px"], i["err_center_px"], i["err_k1"],
      c["extrinsic_err_rot_deg"], 1e3 * c["extrinsic_err_pos_m"], m["final_state"], 1e3 * m["observer"]["pos_rmse_m"]))
sys.exit(0 if abs(i["believed_err_focal_px"] - 10.24) < 1e-6 and abs(i["believed_err_center_px"] - 10) < 1e-6 and
         abs(i["believed_err_k1"] - 0.02) < 1e-9 and i["refined"] == "all" and i["auto_sigmas"] > 20 and
         i["err_focal_px"] < 3.3 and i["err_center_px"] < 0.65 and i["err_k1"] < 2.2e-3 and c["extrinsic_err_rot_deg"] < 0.1 and
         m["final_state"] == "READY" and m["tracking_losses"] == 0 and m["observer"]["pos_rmse_m"] < 0.00125 else 1)
PYEOF
then ok "believed intrinsics off: refined, back within 3.3 px / 0.65 px / 2.2e-3; the half-circles READY through them"
else ko "believed intrinsics off"; tail -5 "$OUT/intr.log" | sed 's/^/    /'; fi

# an occluder crossing the view during the holds of pose 4: its windows lose their edges, counted; the estimate holds
{ cat scenarios/calibrate-short.ini; printf '\n[fault.1]\nkind = occluder\nat_s = 1.5\nduration_s = 1.5\n'; } >"$OUT/occ.ini"
if "$BIN" "$OUT/occ.ini" --out "$OUT/occ" --quiet >"$OUT/occ.log" 2>&1 && "$PY" - "$OUT/occ/calibration.json" <<'PYEOF'
import json, sys
c = json.load(open(sys.argv[1]))
i = c["images"]
print("    occluder: %d windows and %d rods without both edges, %d outliers: camera %.5f deg %.4f mm off"
      % (i["windows_without_edges"], i["rods_without_both_edges"], c["outliers"], c["extrinsic_err_rot_deg"], 1e3 * c["extrinsic_err_pos_m"]))
sys.exit(0 if i["windows_without_edges"] > 0 and i["rods_without_both_edges"] > 0 and c["poses"] == 8 and
         c["extrinsic_err_rot_deg"] < 0.05 and c["extrinsic_err_pos_m"] < 0.0005 else 1)
PYEOF
then ok "occluder: edges not found counted, the camera within the bounds"
else ko "occluder"; tail -5 "$OUT/occ.log" | sed 's/^/    /'; fi

# a drive fault at 3.6 s stops the robot after pose 5: the last three poses are not reached, said so, and the
# estimate is made from the five taken
{ cat scenarios/calibrate-short.ini; printf '\n[fault.1]\nkind = drive_fault\nat_s = 3.6\ntarget = 2\n'; } >"$OUT/df.ini"
if "$BIN" "$OUT/df.ini" --out "$OUT/df" >"$OUT/df.log" 2>&1 && grep -q 'pose  8/8 .* not reached' "$OUT/df.log" &&
    "$PY" - "$OUT/df/calibration.json" <<'PYEOF'
import json, sys
c = json.load(open(sys.argv[1]))
print("    drive fault: %d poses taken, %d not reached: camera %.5f deg %.4f mm off"
      % (c["poses"], c["poses_unreached"], c["extrinsic_err_rot_deg"], 1e3 * c["extrinsic_err_pos_m"]))
sys.exit(0 if c["poses"] == 5 and c["poses_unreached"] == 3 and [p["reached"] for p in c["per_pose"]] == [1] * 5 + [0] * 3 and
         c["extrinsic_err_rot_deg"] < 0.05 and c["extrinsic_err_pos_m"] < 0.0005 else 1)
PYEOF
then ok "poses not reached (a drive fault): skipped with a message, the estimate from the rest"
else ko "poses not reached"; tail -8 "$OUT/df.log" | sed 's/^/    /'; fi

# the calibration loads where the controller's camera is given
sed 's/^duration_s = .*/duration_s = 0.4/' scenarios/circle-2mps.ini >"$OUT/short.ini"
if "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/run" --quiet --no-plots --calibration "$OUT/cal/calibration.ini" \
    >"$OUT/run.log" 2>&1 && grep -q '"final_state": "READY"' "$OUT/run/metrics.json"; then
    ok "calibration.ini in lindy-run --calibration: READY"
else
    ko "calibration.ini in lindy-run --calibration"; tail -5 "$OUT/run.log" | sed 's/^/    /'
fi
if diff <(grep -v '^;' "$OUT/cal/calibration.ini") <(grep -v '^;' "$OUT/run/camera.ini") >/dev/null 2>&1; then
    ok "the run's controller got that camera"
else
    ko "the run's camera.ini is not calibration.ini"
fi

# what the calibration is for: the observer of lindy-observe on the +-1 px half-circles (vision only) stops on
# tracking with the camera 1 deg / 5 mm off (README, Table 3.4's row); through calibration.ini it runs to READY
"$OBS" scenarios/observe-halfcircle-px.ini --out "$OUT/obs0" --no-plots --quiet --set noise.calib_rot_deg=1 \
    --set noise.calib_pos_m=0.005 >"$OUT/obs0.log" 2>&1
"$OBS" scenarios/observe-halfcircle-px.ini --out "$OUT/obs1" --no-plots --quiet --calibration "$OUT/cal/calibration.ini" \
    >"$OUT/obs1.log" 2>&1
if "$PY" - "$OUT/obs0/metrics.json" "$OUT/obs1/metrics.json" <<'PYEOF'
import json, sys
m0, m1 = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
o = m1["observer"]
print("    lindy-observe, half-circles +-1 px: 1 deg / 5 mm camera %s (%s at %.3f s); calibrated %s, pos RMSE %.3f mm, "
      "Hausdorff %.3f mm" % (m0["final_state"], m0["fault"], m0["fault_t_s"], m1["final_state"], 1e3 * o["pos_rmse_m"],
      1e3 * o["pos_hausdorff_m"]))
sys.exit(0 if m0["final_state"] == "SAFE" and m1["final_state"] == "READY" and o["pos_rmse_m"] < 0.001 else 1)
PYEOF
then ok "calibration.ini in lindy-observe --calibration: the run the believed camera stops is READY"
else ko "lindy-observe --calibration"; tail -3 "$OUT/obs1.log" | sed 's/^/    /'; fi

# refused NAME PATTERN CMD...: exit 1 and PATTERN on stderr
refused() {
    local name=$1 pat=$2; shift 2
    "$@" >"$OUT/r.out" 2>"$OUT/r.err"
    local rc=$?
    if [ $rc -eq 1 ] && grep -q -- "$pat" "$OUT/r.err"; then
        ok "$name: exit 1, $(head -1 "$OUT/r.err" | cut -c1-150)"
    else
        ko "$name: exit $rc, expected 1 and '$pat'"; sed 's/^/    /' "$OUT/r.err"
    fi
}
sed 's/^poses = .*/poses = 2/' scenarios/calibrate-short.ini >"$OUT/few.ini"
refused "too few poses" "poses = 2: expected 3 .. 16" "$BIN" "$OUT/few.ini" --out "$OUT/few"
sed 's/^candidates = .*/candidates = 40\nbox_frac = 1e-12/' scenarios/calibrate-short.ini >"$OUT/degen.ini"
refused "degenerate pose set" "identical-poses" "$BIN" "$OUT/degen.ini" --out "$OUT/degen"
sed 's/^poses = .*/poses = 8\nposes_max = 9/' scenarios/calibrate-short.ini >"$OUT/key.ini"
refused "unknown [calibration] key" "unknown key 'poses_max'" "$BIN" "$OUT/key.ini" --out "$OUT/key"
sed 's/^poses = .*/poses = 8\nintrinsics = focal,skew/' scenarios/calibrate-short.ini >"$OUT/intrk.ini"
refused "unknown intrinsics name" "intrinsics = 'focal,skew': expected auto, none, all" "$BIN" "$OUT/intrk.ini" --out "$OUT/intrk"
refused "missing scenario" "$OUT/none.ini" "$BIN" "$OUT/none.ini" --out "$OUT/none"
refused "lindy-run without its --calibration file" "--calibration: $OUT/missing.ini" \
    "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/run2" --quiet --calibration "$OUT/missing.ini"
refused "lindy-observe without its --calibration file" "--calibration: $OUT/missing.ini" \
    "$OBS" scenarios/observe-halfcircle-px.ini --out "$OUT/obs2" --no-plots --quiet --calibration "$OUT/missing.ini"
refused "lindy-calibrate without --out" "--out DIR is required" "$BIN" scenarios/calibrate-short.ini

echo "calibrate: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
