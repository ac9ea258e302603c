#!/usr/bin/env bash
# Process-level tests of lindy-plant, lindy-stub-ctl, lindy-cia402-master and lindy-camera-shot:
#   (a) lockstep determinism with the playback source (same seed: identical
#       logs; another seed and mass error: different logs);
#   (b) the LCM tick/ack handshake against lindy-stub-ctl in a separate
#       process, twice, with identical logs, equal to the in-process stub's;
#   (c) bad command line and config rejected with exit 1 and a message;
#   (d) realtime mode with the stub source reports its overruns;
#   (e) the CAN source against lindy-cia402-master on a loopback CAN bus,
#       twice, with identical logs (the SYNC as the lockstep tick);
#   (g) sync mode with the master killed (kill -9) while its drives produce
#       torque: the plant runs on by its own clock and each drive's RPDO
#       event timer stops it, as on a rig; a SYNC-timed plant would stand
#       still until its SYNC timeout instead.
# Every process runs under `timeout`; background processes die with the script.
# Usage: bash tests/sim/plant_process_test.sh   (from the repository root, after make build)
set -u
PLANT=build/bin/lindy-plant
CTL=build/bin/lindy-stub-ctl
MASTER=build/bin/lindy-cia402-master
SHOT=build/bin/lindy-camera-shot
TMO="timeout 60"
# A private multicast port per run, so parallel runs and other LCM users do not cross-talk.
PORT=$((20000 + $$ % 30000))
URL="udpm://239.255.76.67:${PORT}?ttl=0"
CANBUS="loopback:239.255.76.69:${PORT}"
DIR=$(mktemp -d /tmp/lindy_plant_test.XXXXXX)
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

for b in "$PLANT" "$CTL" "$MASTER"; do
    [ -x "$b" ] || { echo "plant-process: $b missing (run make build)"; echo "plant-process: 0 passed, 1 failed"; exit 1; }
done

#---------------------------------------------------------------- (a) playback determinism
playback() { # seed, log, extra args...
    local seed=$1 log=$2
    shift 2
    $TMO "$PLANT" --source playback --traj circle --duration 0.5 --seed "$seed" --lcm-url "$URL" --log "$log" "$@" \
        >"$log.out" 2>&1
}
if playback 7 "$DIR/A" && playback 7 "$DIR/B" && cmp -s "$DIR/A" "$DIR/B" && [ -s "$DIR/A" ]; then
    ok "playback: same seed, identical logs ($(stat -c %s "$DIR/A") bytes)"
else
    ko "playback: same seed, identical logs" "$DIR/A.out"
fi
if playback 8 "$DIR/C" --mass-frac 0.05 && ! cmp -s "$DIR/A" "$DIR/C"; then
    ok "playback: seed 8 with mass error gives a different log"
else
    ko "playback: seed 8 with mass error gives a different log" "$DIR/C.out"
fi
if [ "$(stat -c %s "$DIR/A" 2>/dev/null)" = $((250 * (4 + 648))) ]; then
    ok "playback: 250 framed ground-truth messages in the log"
else
    ko "playback: 250 framed ground-truth messages in the log"
fi

# The playback source plays the scenario's [trajectory] exactly, every type: the
# keys of the thesis motion give --traj's log bit for bit, other keys another.
scenario_play() { # log, ini text, extra args...
    local log=$1
    printf '%b' "$2" >"$log.ini"
    shift 2
    $TMO "$PLANT" --config "$log.ini" --source playback --duration 0.5 --seed 7 --lcm-url "$URL" --log "$log" "$@" \
        >"$log.out" 2>&1
}
SQ='[trajectory]\ntype = square\nsize_m = 0.08\nplanes = xy\nrotate_x_deg = 60\npeak_speed_mps = 0.25\npeak_accel_mps2 = 1\n'
if scenario_play "$DIR/F" '[trajectory]\ntype = circle\nsize_m = 0.2\nplanes = xy xz yz\n' && cmp -s "$DIR/A" "$DIR/F"; then
    ok "playback: the thesis circle's keys play --traj circle"
else
    ko "playback: the thesis circle's keys play --traj circle" "$DIR/F.out"
fi
if playback 7 "$DIR/G" --traj square && scenario_play "$DIR/H" "$SQ" && cmp -s "$DIR/G" "$DIR/H" &&
    scenario_play "$DIR/I" "${SQ/size_m = 0.08/size_m = 0.04}" && ! cmp -s "$DIR/H" "$DIR/I"; then
    ok "playback: the thesis square's keys play --traj square, another size another motion"
else
    ko "playback: the thesis square's keys play --traj square, another size another motion" "$DIR/I.out"
fi
for t in 'lissajous\ntheta_amp_rad = 0.2\nsize_m = 0.1' 'waypoints\nwaypoints = 0 0 0 0; 0.03 0 -0.02 0.2; 0 0.02 0 0'; do
    name=${t%%\\n*}
    if scenario_play "$DIR/T-$name" "[trajectory]\ntype = $t\n" && [ -s "$DIR/T-$name" ]; then
        ok "playback: plays type = $name"
    else
        ko "playback: plays type = $name" "$DIR/T-$name.out"
    fi
done

#---------------------------------------------------------------- (b) LCM handshake
# Starts the controller and waits until it has subscribed: a tick sent
# before that would be lost and cost a resend.
start_ctl() { # count, stderr file
    $TMO "$CTL" --count "$1" --lcm-url "$URL" 2>"$2" &
    ctl_pid=$!
    bg_pids+=("$ctl_pid")
    for _ in $(seq 100); do
        grep -q "ready" "$2" 2>/dev/null && return 0
        sleep 0.05
    done
    return 1
}
handshake() { # log
    local log=$1
    start_ctl 100 "$log.ctl" || { echo "controller not ready" >"$log.out"; return 1; }
    $TMO "$PLANT" --source lcm --duration 0.2 --lcm-url "$URL" --log "$log" >"$log.out" 2>&1
    local rc=$?
    [ "$rc" -eq 0 ] || kill "$ctl_pid" 2>/dev/null
    wait "$ctl_pid" || rc=3
    [ "$rc" -eq 0 ] && grep -q "periods 100," "$log.out" && grep -q "ack timeouts 0," "$log.out" &&
        grep -q "rejected inputs 0 " "$log.out" && grep -q "acks sent 100," "$log.ctl"
}
if handshake "$DIR/L1"; then
    ok "lcm: 100 periods, 0 ack timeouts, controller sent 100 acks"
else
    ko "lcm: 100 periods, 0 ack timeouts, controller sent 100 acks" "$DIR/L1.out"
fi
if handshake "$DIR/L2" && cmp -s "$DIR/L1" "$DIR/L2"; then
    ok "lcm: two lockstep runs give identical logs"
else
    ko "lcm: two lockstep runs give identical logs" "$DIR/L2.out"
fi
# The in-process stub applies the same law to the same measurements.
$TMO "$PLANT" --source stub --duration 0.2 --lcm-url "$URL" --log "$DIR/S" >"$DIR/S.out" 2>&1
if cmp -s "$DIR/L1" "$DIR/S"; then
    ok "lcm: log identical to the in-process stub's"
else
    ko "lcm: log identical to the in-process stub's" "$DIR/S.out"
fi
# Without a controller the bounded wait ends the run with exit 2 and the summary.
$TMO "$PLANT" --source lcm --duration 0.2 --lcm-url "$URL" --ack-timeout 0.3 >"$DIR/T.out" 2>&1
rc=$?
if [ "$rc" -eq 2 ] && grep -q "ack timeouts 1," "$DIR/T.out" && grep -q "no ack for tick 0" "$DIR/T.out"; then
    ok "lcm: no controller -> ack timeout, exit 2, summary printed"
else
    ko "lcm: no controller -> ack timeout, exit 2 (got $rc)" "$DIR/T.out"
fi

#---------------------------------------------------------------- (c) bad input
printf '[scenario]\nseed = 3\n[noise]\nmass_fra = 0.1\n' >"$DIR/bad.ini"
reject() { # expected message, args...
    local want=$1
    shift
    $TMO "$PLANT" --lcm-url "$URL" "$@" >"$DIR/bad.out" 2>&1
    local rc=$?
    if [ "$rc" -eq 1 ] && grep -qF -- "$want" "$DIR/bad.out"; then
        ok "rejects $* (exit 1)"
    else
        ko "rejects $* (exit $rc, want 1 and '$want')" "$DIR/bad.out"
    fi
}
reject "unknown option '--bogus'" --bogus
reject "expected one of lockstep | realtime" --mode bogus
reject "expected a number in (0, 86400]" --duration -1
reject "bad.ini:4: [noise] mass_fra: unknown key" --config "$DIR/bad.ini"
reject "--traj 'lissajous': expected one of the thesis motions" --source playback --traj lissajous

#---------------------------------------------------------------- (d) realtime
$TMO "$PLANT" --source stub --mode realtime --duration 0.2 --lcm-url "$URL" >"$DIR/R.out" 2>&1
rc=$?
over=$(sed -n 's/.*realtime overruns \([0-9]*\),.*/\1/p' "$DIR/R.out")
rtf=$(sed -n 's/.*real-time factor \([0-9.]*\).*/\1/p' "$DIR/R.out")
if [ "$rc" -eq 0 ] && [ -n "$over" ] && grep -q "periods 100," "$DIR/R.out"; then
    ok "realtime: 100 periods, $over overruns, real-time factor $rtf"
else
    ko "realtime: stub source for 0.2 s (exit $rc)" "$DIR/R.out"
fi

#---------------------------------------------------------------- (e) CAN drives
# 100 periods = 99 torque cycles + the master's disabling SYNC. Either may
# start first: the master repeats its NMT reset until every drive has booted.
can_run() { # log
    local log=$1
    $TMO "$MASTER" --can-bus "$CANBUS" --cycles 99 >"$log.master" 2>&1 &
    local mpid=$!
    bg_pids+=("$mpid")
    $TMO "$PLANT" --source can --can-bus "$CANBUS" --duration 0.2 --lcm-url "$URL" --log "$log" >"$log.out" 2>&1
    local rc=$?
    [ "$rc" -eq 0 ] || kill "$mpid" 2>/dev/null
    wait "$mpid" || rc=3
    cat "$log.master" >>"$log.out"
    viol=$(sed -n 's/.*max loop violation \([0-9.e+-]*\) m.*/\1/p' "$log.out")
    load=$(sed -n 's/.*bus load last [0-9.]* %, max \([0-9.]*\) %.*/\1/p' "$log.out")
    [ "$rc" -eq 0 ] && grep -q "periods 100," "$log.out" && grep -q "SYNC timeouts 0," "$log.out" &&
        grep -q "SYNCs 100, cycles with every drive enabled 96, timeouts 0, faults seen 0" "$log.out" &&
        awk -v v="$viol" -v l="$load" 'BEGIN { exit !(v != "" && v < 1e-5 && l != "" && l <= 60) }'
}
if can_run "$DIR/C1"; then
    ok "can: 100 periods over CAN, master and plant exit 0, loop violation $viol m, peak bus load $load %"
else
    ko "can: 100 periods over CAN, master and plant exit 0" "$DIR/C1.out"
fi
if can_run "$DIR/C2" && cmp -s "$DIR/C1" "$DIR/C2"; then
    ok "can: two lockstep runs over CAN give identical logs"
else
    ko "can: two lockstep runs over CAN give identical logs" "$DIR/C2.out"
fi

# (f) full-frame picture: a 1024 x 1024 PGM with back light and the legs' silhouettes
if $TMO "$SHOT" --traj circle --at 0.3 --out "$DIR/shot.pgm" 2>"$DIR/shot.err" &&
   python3 - "$DIR/shot.pgm" <<'PY'
import sys
d = open(sys.argv[1], "rb").read()
head = b"P5\n1024 1024\n255\n"
assert d.startswith(head) and len(d) == len(head) + 1024 * 1024, "not a 1024x1024 PGM"
px = d[len(head):]
dark = sum(1 for b in px[::7] if b < 60) / len(px[::7])
bright = sum(1 for b in px[::7] if b > 200) / len(px[::7])
assert 0.01 < dark < 0.3 and bright > 0.6, f"dark {dark:.3f} bright {bright:.3f}"
PY
then
    ok "camera: full-frame picture with silhouettes on back light"
else
    ko "camera: full-frame picture" "$DIR/shot.err"
fi

#---------------------------------------------------------------- (g) sync mode, master gone
# 1 s of plant time; the master is killed 0.5 s of wall time after it started (during its
# torque cycles). The plant must complete all 500 periods within the 2 s SYNC bound counted from
# the master's last SYNC, run the periods after it on its own clock, at wall speed, and every
# drive must have left operation by its RPDO event timer.
"$MASTER" --can-bus "$CANBUS" --cycles 100000 --realtime --quiet >"$DIR/G.master" 2>&1 &
gm=$!
bg_pids+=("$gm")
$TMO "$PLANT" --source can --mode sync --can-bus "$CANBUS" --duration 1.0 --ack-timeout 2 --lcm-url "$URL" >"$DIR/G.out" 2>&1 &
gp=$!
sleep 0.5
{ kill -9 "$gm"; wait "$gm"; } 2>/dev/null
wait "$gp"; rc=$?
silent=$(sed -n 's/.*periods run with the master silent \([0-9]*\),.*/\1/p' "$DIR/G.out")
wall=$(sed -n 's/.*wall time \([0-9.]*\) s.*/\1/p' "$DIR/G.out")
timeouts=$(grep -c "RPDO timeouts 1," "$DIR/G.out")
if [ "$rc" -eq 0 ] && grep -q "mode sync" "$DIR/G.out" && grep -q "periods 500," "$DIR/G.out" && [ "$timeouts" -eq 4 ] &&
    awk -v n="$silent" -v w="$wall" 'BEGIN { exit !(n != "" && n >= 100 && n < 500 && w != "" && w >= 0.002 * n) }'; then
    ok "sync: master killed, $silent periods on the plant's clock ($wall s of wall time), every drive stopped by its RPDO timer"
else
    ko "sync: master killed: the plant must run on and the drives stop by their RPDO timers (exit $rc)" "$DIR/G.out"
fi

echo "plant-process: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
