#!/bin/bash
# The VM part of `make test`, run INSIDE the SocketCAN VM by tests/vm/vm_test.sh
# (root, host / read-only with an overlay, vcan0 up, OUT read-write).
#
#   a) the CAN transport tests (tests/hal/test_can*.c: test_can, test_can_loopback,
#      test_can_socketcan; plain and ASan), the SocketCAN cases on real
#      AF_CAN/CAN_RAW: vcan0, plus two vcans behind slow tbf qdiscs for EAGAIN
#      and ENOBUFS;
#   b) a short lockstep HIL scenario over socketcan:vcan0 and the same over
#      loopback: same telemetry hash, same metrics;
#   c) candump -L vcan0 of run (b), decoded with the EDS (decode_candump.py),
#      and lindy-run's own can.log of that run the same frames, which
#      canplayer plays back onto vcan0;
#   d) python-canopen as the master of one emulated drive (canopen_master.py).
#
# Writes one line per test to OUT/results.txt ("PASS name seconds detail" or
# "FAIL name seconds reason"); the host prints the verdict.
set -u
OUT=${1:?usage: guest_tests.sh OUTDIR}
[ -n "${LINDY_IN_VM:-}" ] || { echo "guest_tests.sh runs inside the VM (tests/vm/vm_test.sh)" >&2; exit 2; }
RES=$OUT/results.txt
: >"$RES"
PY=build/venv/bin/python
EDS=hal/canopen/lindy_drive.eds
# The binaries of test (a), under build/test/{rel,asan}/hal/ (tests/vm/vm_test.sh checks them too).
CAN_TESTS="test_can test_can_loopback test_can_socketcan"
# A copy of the thesis circle, cut short so that two runs under TCG fit the
# time budget (about 38 s each here, 1.3 s natively for 2.4 s).
SCEN_SRC=scenarios/circle-2mps.ini
SCEN=$OUT/vm-circle.ini
DURATION_S=${LINDY_VM_DURATION_S:-1.0}

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$(now)" 'BEGIN{printf "%.1f", b-a}'; }
record() { # name verdict start detail
    echo "$2 $1 $(secs "$3") $4" >>"$RES"
    echo "vm-guest: $2 $1 ($(secs "$3") s): $4"
}

#---------------------------------------------------------------- a) transport tests
t=$(now)
ok=1
detail=
for i in 1 2; do
    ip link add dev vcan$i type vcan && ip link set up vcan$i || { ok=0; detail="vcan$i could not be created"; }
done
# vcan1: 1 kbit/s behind a queue longer than any send buffer -> the socket's
# send buffer fills first (EAGAIN). vcan2: a 64-byte queue -> the qdisc drops
# (ENOBUFS), as a CAN controller's full transmit queue does.
tc qdisc add dev vcan1 root tbf rate 1kbit burst 64 limit 100000 || { ok=0; detail="tc tbf on vcan1 failed"; }
tc qdisc add dev vcan2 root tbf rate 1kbit burst 64 limit 64 || { ok=0; detail="tc tbf on vcan2 failed"; }
if [ $ok = 1 ]; then
    for v in rel asan; do
        log=$OUT/a-test_can-$v.log
        : >"$log"
        rc=0
        rcs=
        for b in $CAN_TESTS; do
            echo "== build/test/$v/hal/$b" >>"$log"
            LINDY_TEST_SOCKETCAN=vcan0 LINDY_TEST_VCAN_SLOW=vcan1 LINDY_TEST_VCAN_QFULL=vcan2 \
                timeout 120 build/test/$v/hal/$b >>"$log" 2>&1
            r=$?
            rcs="$rcs $b $r"
            [ $r -ne 0 ] && rc=$r
        done
        n=$(grep -c '^\[       OK \] test_sc_' "$log")
        skipped=$(grep '^\[  SKIPPED \] test_sc_' "$log" | sed 's/.*\] //' | sort -u | tr '\n' ' ')
        if [ $rc -ne 0 ] || [ -n "$skipped" ] || [ "$n" -lt 6 ]; then
            ok=0
            detail="$detail CAN tests ($v): exit status$rcs, $n SocketCAN cases ok, skipped: ${skipped:-none};"
            grep -E '^\[  (FAILED|ERROR)|ERROR|error:' "$log" | head -8 | sed 's/^/    /'
        else
            detail="$detail $v: $(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END{print s+0}') cases ($n on vcan);"
        fi
    done
    grep -h 'frames accepted' "$OUT"/a-test_can-rel.log | sed 's/^/    /'
fi
record a_socketcan_transport "$([ $ok = 1 ] && echo PASS || echo FAIL)" "$t" "$detail"

#---------------------------------------------------------------- b) + c) HIL over vcan0
sed -e "s/^duration_s *=.*/duration_s = $DURATION_S/" -e 's/^name *=.*/name = vm-circle/' "$SCEN_SRC" >"$SCEN"
grep -q "^duration_s = $DURATION_S" "$SCEN" || echo "vm-guest: $SCEN_SRC has no duration_s line" >&2
t=$(now)
candump -L vcan0 >"$OUT/candump.log" 2>"$OUT/candump.err" &
cd_pid=$!
sleep 0.3
timeout 200 build/bin/lindy-run "$SCEN" --lockstep --bus socketcan:vcan0 --out "$OUT/b-socketcan" --no-plots --quiet \
    >"$OUT/b-socketcan.log" 2>&1
rc_sc=$?
sleep 0.2
kill "$cd_pid" 2>/dev/null
wait "$cd_pid" 2>/dev/null
t_sc=$(secs "$t")
t2=$(now)
timeout 200 build/bin/lindy-run "$SCEN" --lockstep --bus loopback --out "$OUT/b-loopback" --no-plots --quiet \
    >"$OUT/b-loopback.log" 2>&1
rc_lb=$?
t_lb=$(secs "$t2")
if [ $rc_sc -ne 0 ] || [ $rc_lb -ne 0 ]; then
    tail -5 "$OUT/b-socketcan.log" "$OUT/b-loopback.log" | sed 's/^/    /'
    record b_hil_vcan0 FAIL "$t" "lindy-run exit status: socketcan:vcan0 $rc_sc, loopback $rc_lb (logs in $OUT)"
else
    cmp=$("$PY" tests/vm/compare_metrics.py "$OUT/b-socketcan/metrics.json" "$OUT/b-loopback/metrics.json" 2>&1)
    rc=$?
    echo "$cmp" | sed 's/^/    /'
    hash=$(echo "$cmp" | sed -n 's/.*telemetry_hash \([0-9a-f]*\) vs.*/\1/p')
    final=$("$PY" -c 'import json,sys; m=json.load(open(sys.argv[1])); print(m["final_state"], m["cycles"])' \
        "$OUT/b-socketcan/metrics.json")
    record b_hil_vcan0 "$([ $rc = 0 ] && echo PASS || echo FAIL)" "$t" \
        "telemetry_hash $hash on both buses; final state, cycles: $final; socketcan run ${t_sc} s, loopback ${t_lb} s"
fi

t=$(now)
cycles=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["cycles"])' "$OUT/b-socketcan/metrics.json" \
    2>/dev/null)
if [ -z "$cycles" ] || [ ! -s "$OUT/candump.log" ]; then
    record c_candump_decode FAIL "$t" "no capture or no metrics from run (b): $(head -c 200 "$OUT/candump.err")"
else
    "$PY" tests/vm/decode_candump.py "$OUT/candump.log" "$EDS" --nodes 1,2,3,4 --cycles "$cycles" \
        >"$OUT/c-decode.log" 2>&1
    rc=$?
    grep -E 'FAIL|Traceback|Error' "$OUT/c-decode.log" | head -10 | sed 's/^/    /'
    # lindy-run's own record of the bus (DIR/can.log, its tap on vcan0) is candump's, frame for frame
    awk '{print $3}' "$OUT/candump.log" >"$OUT/c-candump.frames"
    awk '{print $3}' "$OUT/b-socketcan/can.log" >"$OUT/c-tap.frames" 2>/dev/null
    # ... and can-utils' canplayer plays it back onto vcan0 (at the run's pace), where candump hears
    # it all: under TCG candump reads slower than 500 Hz of frames come, so its buffer holds the
    # backlog (-r) and it ends when it has them all (-n; the timeout when some never came)
    candump -L -r 16777216 -n "$(wc -l <"$OUT/c-tap.frames")" vcan0 >"$OUT/c-replay.log" 2>>"$OUT/candump.err" &
    cd_pid=$!
    sleep 0.3
    timeout 60 canplayer -I "$OUT/b-socketcan/can.log" 2>"$OUT/c-canplayer.err"
    rc_play=$?
    for _ in $(seq 300); do kill -0 "$cd_pid" 2>/dev/null || break; sleep 0.1; done
    kill "$cd_pid" 2>/dev/null
    wait "$cd_pid" 2>/dev/null
    awk '{print $3}' "$OUT/c-replay.log" >"$OUT/c-replay.frames"
    if [ -s "$OUT/c-tap.frames" ] && cmp -s "$OUT/c-candump.frames" "$OUT/c-tap.frames"; then
        tap="lindy-run's can.log the same $(wc -l <"$OUT/c-tap.frames") frames"
    else
        tap="lindy-run's can.log ($(wc -l <"$OUT/c-tap.frames" 2>/dev/null) frames) differs from candump's"
        rc=1
    fi
    if [ $rc_play -eq 0 ] && cmp -s "$OUT/c-tap.frames" "$OUT/c-replay.frames"; then
        tap="$tap, canplayer plays them back"
    else
        tap="$tap, canplayer (exit $rc_play: $(head -c 120 "$OUT/c-canplayer.err")) played $(wc -l <"$OUT/c-replay.frames") frames back"
        rc=1
    fi
    record c_candump_decode "$([ $rc = 0 ] && echo PASS || echo FAIL)" "$t" \
        "$(wc -l <"$OUT/candump.log") frames, $tap; $(grep -c '^decode: ok' "$OUT/c-decode.log") checks ok, $(tail -1 "$OUT/c-decode.log")"
fi

#---------------------------------------------------------------- d) python-canopen master
t=$(now)
timeout 150 "$PY" tests/vm/canopen_master.py --bus vcan0 --eds "$EDS" --plant build/bin/lindy-plant \
    --out "$OUT/d-canopen" >"$OUT/d-canopen.log" 2>&1
rc=$?
grep -E '^master: ' "$OUT/d-canopen.log" | sed 's/^/    /'
[ $rc -ne 0 ] && tail -15 "$OUT/d-canopen.log" | grep -v '^master: ' | sed 's/^/    /'
record d_python_canopen "$([ $rc = 0 ] && echo PASS || echo FAIL)" "$t" \
    "$(grep -c '^master: ok' "$OUT/d-canopen.log") checks ok; $(tail -1 "$OUT/d-canopen.log")"

grep -q '^FAIL' "$RES" && exit 1
exit 0
