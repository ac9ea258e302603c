#!/usr/bin/env bash
# Process-level tests of lindy-plant with robot = gough_stewart (six S-P-S legs, the pose [E, R]):
#   (a) the CAN source against lindy-cia402-master on a loopback CAN bus: the six CiA 402 drives
#       (ball-screw legs: forces in N, positions in m) boot, enable and hold the platform at
#       home; the ground truth carries six motors and a pose whose r turns x_e as the plant's R
#       does (tests/sim/gough_truth_check.py hold); two short runs give identical logs;
#   (b) the playback of the SE(3) circle (sim/traj_se3.h): the pose follows it
#       (gough_truth_check.py circle);
#   (c) a torque_saturation fault on drive 6 caps that leg's force only, over its window;
#   (d) what the plant refuses for it, with exit 1 and a message: the stub source, a motion
#       other than the circle, an occlusion of one leg, a fault target past its six drives;
#   (e) the camera on: the run completes;
#   (f) scenarios/gough-circle.ini through lindy-run (lindy-ctl over CAN, the camera over LCM):
#       READY, the pistons' ROIs fitted, the tracking and the six motors' IDM within bounds.
# Every process runs under `timeout`; background processes die with the script.
# Usage: bash tests/sim/plant_gough_test.sh   (from the repository root, after make build)
set -u
PLANT=build/bin/lindy-plant
MASTER=build/bin/lindy-cia402-master
CHECK=tests/sim/gough_truth_check.py
TMO="timeout 60"
# A private multicast port per run, so parallel runs and other LCM users do not cross-talk.
PORT=$((20000 + ($$ + 7919) % 30000))
URL="udpm://239.255.76.67:${PORT}?ttl=0"
CANBUS="loopback:239.255.76.70:${PORT}"
DIR=$(mktemp -d /tmp/lindy_plant_gough.XXXXXX)
pass=0
fail=0
bg_pids=()

cleanup() {
    for p in "${bg_pids[@]}"; do kill "$p" 2>/dev/null; done
    wait 2>/dev/null
    rm -rf "$DIR"
}
trap cleanup EXIT INT TERM

ok() { pass=$((pass + 1)); echo "ok    $1"; }
ko() {
    fail=$((fail + 1))
    echo "FAIL  $1"
    [ -n "${2:-}" ] && [ -f "$2" ] && sed 's/^/      /' "$2" | tail -15
}

for b in "$PLANT" "$MASTER"; do
    [ -x "$b" ] || { echo "plant-gough: $b missing (run make build)"; echo "plant-gough: 0 passed, 1 failed"; exit 1; }
done

#---------------------------------------------------------------- (a) six drives over CAN
# 500 periods = 499 torque cycles + the master's disabling SYNC; either may start first.
can_run() { # log, extra plant args...
    local log=$1
    shift
    $TMO "$MASTER" --robot gough_stewart --can-bus "$CANBUS" --cycles 499 --timeout 5 >"$log.master" 2>&1 &
    local mpid=$!
    bg_pids+=("$mpid")
    $TMO "$PLANT" --robot gough_stewart --source can --can-bus "$CANBUS" --duration 1.0 --lcm-url "$URL" \
        --log "$log" "$@" >"$log.out" 2>&1
    local rc=$?
    [ "$rc" -eq 0 ] || kill "$mpid" 2>/dev/null
    wait "$mpid" || rc=3
    cat "$log.master" >>"$log.out"
    return $rc
}
if can_run "$DIR/A1" && grep -q "6 drives, 499 cycles" "$DIR/A1.out" && grep -q "periods 500," "$DIR/A1.out" &&
    grep -q "SYNCs 500, cycles with every drive enabled 496, timeouts 0, faults seen 0, EMCY 0" "$DIR/A1.out" &&
    [ "$(grep -c "^  drive [1-6]: ready to switch on, statusword 0x0231, SYNCs 500, RPDO timeouts 0" "$DIR/A1.out")" = 6 ] &&
    grep -q "final statuswords 0x0231 0x0231 0x0231 0x0231 0x0231 0x0231" "$DIR/A1.out"; then
    ok "can: six drives boot, enable for 496 cycles and end in ready to switch on"
else
    ko "can: six drives boot, enable for 496 cycles and end in ready to switch on" "$DIR/A1.out"
fi
if line=$(python3 "$CHECK" hold "$DIR/A1" 2>&1); then
    ok "can: $line"
else
    echo "$line" >"$DIR/A1.check"
    ko "can: the ground truth of the hold" "$DIR/A1.check"
fi
# Two short runs give identical logs, as the Quattro's do (plant_process_test.sh (e)). Over 500
# periods they do not, for the Quattro too: the wall-clock parts of the master (its heartbeat, its
# timeouts) change, from run to run, which cycle some frames share the bus with, and so when the
# PDOs arrive (sim/drive/bus_timing.h).
short_run() { # log
    $TMO "$MASTER" --robot gough_stewart --can-bus "$CANBUS" --cycles 99 >"$1.master" 2>&1 &
    local mpid=$!
    bg_pids+=("$mpid")
    $TMO "$PLANT" --robot gough_stewart --source can --can-bus "$CANBUS" --duration 0.2 --lcm-url "$URL" --log "$1" \
        >"$1.out" 2>&1
    local rc=$?
    [ "$rc" -eq 0 ] || kill "$mpid" 2>/dev/null
    wait "$mpid" || rc=3
    cat "$1.master" >>"$1.out"
    return $rc
}
if short_run "$DIR/A2" && short_run "$DIR/A3" && cmp -s "$DIR/A2" "$DIR/A3" &&
    [ "$(stat -c %s "$DIR/A2")" = $((100 * (4 + 648))) ]; then
    ok "can: two lockstep runs of 100 periods over CAN give identical logs"
else
    ko "can: two lockstep runs of 100 periods over CAN give identical logs" "$DIR/A3.out"
fi

#---------------------------------------------------------------- (b) the SE(3) circle
printf '[scenario]\nrobot = gough_stewart\nduration_s = 1.0\n[trajectory]\ntype = circle\nsize_m = 0.1\npeak_speed_mps = 1.0\ntheta_amp_rad = 0.1\n' \
    >"$DIR/circle.ini"
if $TMO "$PLANT" --config "$DIR/circle.ini" --source playback --lcm-url "$URL" --log "$DIR/B" >"$DIR/B.out" 2>&1 &&
    line=$(python3 "$CHECK" circle "$DIR/B" 2>&1); then
    ok "playback: $line"
else
    echo "${line:-}" >>"$DIR/B.out"
    ko "playback: the pose follows the SE(3) circle" "$DIR/B.out"
fi

#---------------------------------------------------------------- (c) a fault on drive 6
# The cap, 0.005 of the 2388 N peak, is 11.94 N, below the 18.35 N each leg holds with.
printf '[scenario]\nrobot = gough_stewart\nduration_s = 1.0\n[fault.1]\nkind = torque_saturation\nat_s = 0.5\nduration_s = 0.2\nlimit_frac = 0.005\ntarget = 6\n' \
    >"$DIR/sat.ini"
if can_run "$DIR/C" --config "$DIR/sat.ini" && grep -q "fault.1 torque_saturation .*node 6, cap 0.005 of the peak, torque clipped 900 times" "$DIR/C.out" &&
    python3 - "$DIR/C" <<'PY' >>"$DIR/C.out" 2>&1
import sys
sys.path.insert(0, "tests/sim")
from gough_truth_check import read
m = read(sys.argv[1])
cap = 0.005 * 2388.0  # limit_frac of the drives' peak force (N)
win = [g for g in m if 0.5e6 <= g["t_us"] < 0.7e6]
assert len(win) == 100, len(win)
assert all(abs(g["tau"][5] - cap) < 0.2 for g in win), "leg 6 not at the cap"
assert all(abs(t) > 15 for g in win for t in g["tau"][:5]), "another leg capped"
assert all(abs(g["tau"][5]) > 15 for g in m[400:499]), "leg 6 still capped after the window"
PY
then
    ok "fault: torque_saturation on drive 6 caps leg 6 at 11.9 N over its 0.2 s, the other legs untouched"
else
    ko "fault: torque_saturation on drive 6 caps leg 6 only" "$DIR/C.out"
fi

#---------------------------------------------------------------- (d) refusals
refused() { # what, expected text, args...
    local what=$1 want=$2
    shift 2
    $TMO "$PLANT" "$@" >"$DIR/R.out" 2>&1
    local rc=$?
    if [ "$rc" -eq 1 ] && grep -q -- "$want" "$DIR/R.out"; then
        ok "refused: $what (exit 1)"
    else
        ko "refused: $what (exit $rc)" "$DIR/R.out"
    fi
}
refused "the stub source" "the stub's law takes an X4 pose" --robot gough_stewart --source stub --duration 0.1
refused "the square" "type = circle only" --robot gough_stewart --source playback --traj square --duration 0.1
printf '[scenario]\nrobot = gough_stewart\n[fault.1]\nkind = occlusion\ntarget = 2\n' >"$DIR/occ.ini"
refused "an occlusion of one leg" "one piston per leg" --config "$DIR/occ.ini" --source playback --duration 0.1
printf '[scenario]\nrobot = gough_stewart\n[fault.1]\nkind = can_drop\ntarget = 7\n' >"$DIR/t7.ini"
refused "fault target 7" "target = '7'" --config "$DIR/t7.ini" --source playback --duration 0.1
printf '[scenario]\nrobot = quattro\n[fault.1]\nkind = can_drop\ntarget = 5\n' >"$DIR/q5.ini"
refused "fault target 5 on the quattro" "has 4 drives and legs" --config "$DIR/q5.ini" --source playback --duration 0.1

#---------------------------------------------------------------- (e) the camera on
if $TMO "$PLANT" --config "$DIR/circle.ini" --source playback --camera on --duration 0.2 --lcm-url "$URL" \
    >"$DIR/E.out" 2>&1 && grep -q "camera on" "$DIR/E.out" && grep -q "periods 100," "$DIR/E.out"; then
    ok "camera: the playback with the camera on completes"
else
    ko "camera: the playback with the camera on completes" "$DIR/E.out"
fi

#---------------------------------------------------------------- (f) through lindy-run
# The whole wire for six motors: lindy-ctl drives the six legs over CAN, lindy-plant renders the
# pistons' ROIs over LCM and publishes the truth [E, log R] with six motors, lindy-run records and
# scores it. Measured: READY after 786 RUN cycles, 6684 ROIs none lost, tracking 54.3 um mean,
# 116 um max, 0.078 deg, the observer 11.4 um rms, the IDM against the applied forces 0.50 % at
# most, nothing refused or lost.
if [ -x build/bin/lindy-run ] && [ -f scenarios/gough-circle.ini ]; then
    if $TMO build/bin/lindy-run scenarios/gough-circle.ini --lockstep --bus loopback --out "$DIR/F" --quiet --no-plots \
        >"$DIR/F.out" 2>&1 && python3 - "$DIR/F/metrics.json" <<'PY' >>"$DIR/F.out" 2>&1
import json, sys
m = json.load(open(sys.argv[1]))
t, o, i = m["tracking"], m["observer"], m["idm"]
print("gough-circle: %s, %d ROIs, tracking %.1f um mean, observer %.1f um, IDM %.4f" % (
    m["final_state"], m["rois"], 1e6 * t["pos_err_mean_m"], 1e6 * o["pos_rmse_m"], i["nrmse_max"]))
assert m["final_state"] == "READY" and m["run_cycles"] >= 700, m["verdict"]
assert m["rois"] >= 6000 and m["tracking_losses"] == 0
assert t["pos_err_mean_m"] < 1.1e-4 and t["pos_err_max_m"] < 2.4e-4 and t["rot_err_max_deg"] < 0.16
assert o["pos_rmse_m"] < 2.3e-5 and len(i["nrmse"]) == 6 and i["nrmse_max"] < 0.01
assert m["lost_messages"] == {"ground_truth": 0, "telemetry": 0} and m["nonfinite"] == []
assert all(not v for who in m["rejected_by"].values() for v in who.values())
PY
    then
        ok "lindy-run: $(grep '^gough-circle:' "$DIR/F.out")"
    else
        ko "lindy-run: scenarios/gough-circle.ini over CAN and LCM" "$DIR/F.out"
    fi
fi

echo "plant-gough: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
