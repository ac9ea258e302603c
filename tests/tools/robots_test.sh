#!/usr/bin/env bash
# The robots beside the Quattro (README "The robots"):
#  - the Delta (thesis A.2) through the whole HIL stack, lockstep, seed 1: the
#    thesis circle (scenarios/delta-circle-2mps.ini) READY with mean tracking
#    at most 320 um (measured 160 um), the observer's position RMSE at most
#    17 um (8.4 um), the IDM NRMSE against the plant's exact torques at most
#    1.2 % on the arms (0.64 %) and 14 % on the tool motor, whose torque range
#    on a motion that does not turn the tool is small (6.5-7.1 %); the unseen
#    lissajous with the tool turning +-0.5 rad and +-2 px contours
#    (scenarios/delta-lissajous.ini) READY at most 200 um (98 um), observer at
#    most 45 um (22 um), the tool angle's mean error at most 0.03 deg
#    (0.009 deg), no window lost; the camera blackout and the drive fault of
#    the Quattro's fault scenarios end SAFE on it too;
#  - the Gough-Stewart (thesis A.1) through the whole HIL stack, lockstep:
#    its circle (scenarios/gough-circle.ini: 0.1 m at 1 m/s turning 0.1 rad)
#    READY with mean tracking at most 110 um (measured 54.3 um), the rotation's
#    mean error at most 0.083 deg (0.041), the observer's position RMSE at
#    most 23 um (11.4 um), the IDM NRMSE at most 1 % on each of the six legs
#    (0.31-0.50 %), no window lost; cases the scenario was not written on:
#    renderer seed 2 at most 110 um (54.5 um), the circle at 1.4 m/s turning
#    0.06 rad at most 205 um (102.4 um), the plant 10 % off in mass and 0.1 mm
#    in geometry at most 300 um, the issue's goal (187.5 um: the observer is
#    biased by 198 um); the camera blackout and the drive fault end SAFE; a
#    circle outside its workspace box, sequential windows, space = es and the
#    payload estimate are refused with the reason;
#  - what the Delta's camera cannot see: lindy-ctl refuses space = es and bs
#    and fusion = none for it, with exit 1 and the reason;
#  - a robot that moves in part of X4 (the 3-RRR, the five-bar, the
#    Orthoglide: pose_mask) is refused by lindy-ctl, whose observer and laws
#    need all four coordinates;
#  - lindy-model-demo plays the square through the five-bar, the 3-RRR and
#    the Orthoglide without a core error and with the FKM round trip below
#    1e-9 m, and refuses a five-bar square out of its plane (exit 1).
set -u
RUN=build/bin/lindy-run
CTL=build/bin/lindy-ctl
DEMO=build/bin/lindy-model-demo
OUT=$(mktemp -d /tmp/lindy-robots-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   robots $1"; pass=$((pass + 1)); }
ko() { echo "FAIL robots $1"; fail=$((fail + 1)); }

# run NAME SCENARIO: lindy-run lockstep, seed 1
run() {
    if "$RUN" "$2" --lockstep --bus loopback --out "$OUT/$1" --quiet --no-plots >"$OUT/$1.log" 2>&1; then
        ok "$1: lindy-run exit 0"
    else
        ko "$1: lindy-run failed"; tail -5 "$OUT/$1.log"
    fi
}
# check NAME EXPR MESSAGE: a Python expression over m = metrics.json
check() {
    local r
    r=$("$PY" - "$OUT/$1/metrics.json" "$2" <<'PYEOF' 2>&1
import json, sys
m = json.load(open(sys.argv[1]))
t, o, i = m["tracking"], m["observer"], m["idm"]["nrmse"]
print("yes" if eval(sys.argv[2]) else "no", "final %s, tracking mean %.1f um, rot %.4f deg, observer %.1f um, idm %s, losses %s" % (
    m["final_state"], 1e6 * t["pos_err_mean_m"], t["rot_err_mean_deg"], 1e6 * o["pos_rmse_m"],
    " ".join("%.4f" % x for x in i), m["controller"]["camera"]["losses"]))
PYEOF
    )
    case "$r" in yes*) ok "$1: $3 (${r#yes })";; *) ko "$1: $3: $r";; esac
}

run circle scenarios/delta-circle-2mps.ini
check circle 'm["final_state"] == "READY"' "READY"
check circle 't["pos_err_mean_m"] <= 320e-6' "mean tracking <= 320 um"
check circle 'o["pos_rmse_m"] <= 17e-6' "observer position RMSE <= 17 um"
check circle 'max(i[:3]) <= 0.012 and i[3] <= 0.14' "IDM NRMSE <= 1.2 % on the arms, 14 % on the tool motor"

run lissajous scenarios/delta-lissajous.ini
check lissajous 'm["final_state"] == "READY"' "READY"
check lissajous 't["pos_err_mean_m"] <= 200e-6' "mean tracking <= 200 um"
check lissajous 'o["pos_rmse_m"] <= 45e-6' "observer position RMSE <= 45 um"
check lissajous 't["rot_err_mean_deg"] <= 0.03' "tool angle mean error <= 0.03 deg"
check lissajous 'm["controller"]["camera"]["losses"] == 0' "no window lost"

run gough scenarios/gough-circle.ini
check gough 'm["final_state"] == "READY"' "Gough-Stewart READY"
check gough 't["pos_err_mean_m"] <= 110e-6 and t["rot_err_mean_deg"] <= 0.083' "Gough-Stewart mean tracking <= 110 um, 0.083 deg"
check gough 'o["pos_rmse_m"] <= 23e-6' "Gough-Stewart observer position RMSE <= 23 um"
check gough 'len(i) == 6 and max(i) <= 0.01' "Gough-Stewart IDM NRMSE <= 1 % on all six legs"
check gough 'm["controller"]["camera"]["losses"] == 0' "Gough-Stewart: no window lost"
# run_set NAME SCENARIO ARGS...: run with --seed / --set overrides
run_set() {
    local n=$1 sc=$2; shift 2
    if "$RUN" "$sc" --lockstep --bus loopback --out "$OUT/$n" --quiet --no-plots "$@" >"$OUT/$n.log" 2>&1; then
        ok "$n: lindy-run exit 0"
    else
        ko "$n: lindy-run failed"; tail -5 "$OUT/$n.log"
    fi
}
run_set gough-seed2 scenarios/gough-circle.ini --seed 2
check gough-seed2 't["pos_err_mean_m"] <= 110e-6' "Gough-Stewart, renderer seed 2: mean tracking <= 110 um"
run_set gough-fast scenarios/gough-circle.ini --set trajectory.peak_speed_mps=1.4 --set trajectory.theta_amp_rad=0.06
check gough-fast 'm["final_state"] == "READY" and t["pos_err_mean_m"] <= 205e-6' "Gough-Stewart at 1.4 m/s: READY, mean tracking <= 205 um"
run_set gough-pert scenarios/gough-circle.ini --set noise.mass_frac=0.1 --set noise.geometry_m=1e-4
check gough-pert 'm["final_state"] == "READY" and t["pos_err_mean_m"] <= 300e-6' "Gough-Stewart on a perturbed plant: READY, mean tracking <= 300 um"
GS="--set scenario.robot=gough_stewart --set trajectory.size_m=0.1 --set trajectory.peak_speed_mps=1.0 --set trajectory.theta_amp_rad=0.1 --set trajectory.repeat=4 --set observer.acquisition=simultaneous"
for f in camera_blackout drive_fault; do
    # shellcheck disable=SC2086
    if "$RUN" scenarios/fault-$f.ini --lockstep --bus loopback --out "$OUT/gs-$f" --quiet --no-plots $GS >"$OUT/gs-$f.log" 2>&1 &&
        grep -q '"final_state": "SAFE"' "$OUT/gs-$f/metrics.json" && grep -q "SAFE after an injected fault" "$OUT/gs-$f/metrics.json"; then
        ok "fault-$f on the Gough-Stewart: SAFE after the injected fault"
    else
        ko "fault-$f on the Gough-Stewart: $(tail -2 "$OUT/gs-$f.log")"
    fi
done

# the supervision is the robot's too: the Quattro's fault scenarios on the Delta (tool angle by encoder)
for f in camera_blackout drive_fault; do
    if "$RUN" scenarios/fault-$f.ini --lockstep --bus loopback --out "$OUT/$f" --quiet --no-plots \
        --set scenario.robot=delta --set observer.fusion=encoders >"$OUT/$f.log" 2>&1 &&
        grep -q '"final_state": "SAFE"' "$OUT/$f/metrics.json" && grep -q "SAFE after an injected fault" "$OUT/$f/metrics.json"; then
        ok "fault-$f on the Delta: SAFE after the injected fault"
    else
        ko "fault-$f on the Delta: $(tail -2 "$OUT/$f.log")"
    fi
done

# refuse NAME TEXT EXPECTED: lindy-ctl on a scenario of TEXT exits 1 with EXPECTED
refuse() {
    printf "$2" >"$OUT/bad.ini"
    timeout 20 "$CTL" "$OUT/bad.ini" --bus loopback --quiet >"$OUT/bad.log" 2>&1
    local rc=$?
    if [ $rc -eq 1 ] && grep -q "$3" "$OUT/bad.log"; then ok "lindy-ctl refuses $1"; else ko "$1: exit $rc: $(head -2 "$OUT/bad.log")"; fi
}
refuse "ES on the Delta" '[scenario]\nrobot = delta\n[controller]\nspace = es\n' "space = es: not defined for the delta"
refuse "BS on the Delta" '[scenario]\nrobot = delta\n[controller]\nspace = bs\n' "space = bs: not defined for the delta"
refuse "the Delta without encoders" '[scenario]\nrobot = delta\n[observer]\nfusion = none\n' "seen only by the encoder of leg 4"
GSI='[scenario]\nrobot = gough_stewart\n[trajectory]\ntype = circle\nsize_m = 0.1\npeak_speed_mps = 1.0\ntheta_amp_rad = 0.1\nrepeat = 4\n'
refuse "the Gough-Stewart's sequential windows" "${GSI}" "acquisition = sequential: the gough_stewart's observer takes one window on every piston"
refuse "ES on the Gough-Stewart" "${GSI}[observer]\nacquisition = simultaneous\n[controller]\nspace = es\n" "space = es: the gough_stewart (a platform that turns freely) runs lcs only"
refuse "the Gough-Stewart's payload estimate" "${GSI}[observer]\nacquisition = simultaneous\n[controller]\npayload_est = on\n" "payload_est: the regressor does not take the gough_stewart's free rotation"
refuse "a Gough-Stewart circle outside its box" '[scenario]\nrobot = gough_stewart\n[trajectory]\ntype = circle\nsize_m = 0.14\npeak_speed_mps = 1.0\n[observer]\nacquisition = simultaneous\n' "outside the gough_stewart's workspace box"
for r in three_rrr five_bar orthoglide; do
    refuse "the $r" "[scenario]\nrobot = $r\n" "robot = '$r': it moves in [23] of the pose's 4 coordinates"
done

for r in five_bar three_rrr orthoglide; do
    if "$DEMO" --robot "$r" --traj square --rot-x 0 --side 0.06 >"$OUT/demo-$r.log" 2>&1 &&
        grep -q "core errors: none" "$OUT/demo-$r.log" &&
        "$PY" -c "import re,sys; e=float(re.search(r'max position error ([0-9.e+-]+) m', open(sys.argv[1]).read()).group(1)); sys.exit(e > 1e-9)" "$OUT/demo-$r.log"; then
        ok "lindy-model-demo $r: no core error, FKM round trip $(grep -o 'max position error [0-9.e+-]* m' "$OUT/demo-$r.log")"
    else
        ko "lindy-model-demo $r: $(tail -3 "$OUT/demo-$r.log")"
    fi
done
"$DEMO" --robot five_bar --traj square >"$OUT/demo-plane.log" 2>&1
rc=$?
if [ $rc -eq 1 ] && grep -q "moves in the x-y plane only" "$OUT/demo-plane.log"; then ok "lindy-model-demo refuses a five-bar square out of its plane"
else ko "five-bar square out of plane: exit $rc: $(head -2 "$OUT/demo-plane.log")"; fi

echo "robots: $pass passed, $fail failed"
[ $fail -eq 0 ]
