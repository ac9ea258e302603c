#!/usr/bin/env bash
# lindy-run supervises a run and trusts nothing that arrives on the open LCM group
# (issue 16): every case runs in lockstep over a loopback CAN bus.
#  - forged messages into a running run (build/test/tools/lcm-forge): a frame with seq 2^62
#    and status -3, random and all-0xff frames with the right fingerprint, telemetry in state
#    FAULT (seq 2^62, beyond the run, an early cycle: a conflict with the genuine one, both
#    dropped), telemetry and ground truth with NaN,
#    ground truth with seq 2^62, a rig message asking for NaN torques, a ROI request with seq
#    2^62, other types' messages on four channels: the run still ends READY with exit 0,
#    lost_messages 0, every kind counted in metrics.json "rejected", no NaN anywhere;
#  - kill -9 of lindy-run: no lindy-plant or lindy-ctl left 2 s later;
#  - kill -9 of lindy-plant: lindy-run exits 2 within 3 s naming the plant, and lindy-ctl's own
#    record has the plant's silence; lindy-ctl alone ends on its own when its plant has gone;
#  - lindy-ctl, then lindy-plant, stopped (SIGSTOP): named on stderr within 2 s, exit 2;
#  - SIGINT to lindy-run: "interrupted", exit 2, the robot stopped (SAFE), nothing left;
#  - a trajectory that cannot start: lindy-run ends within 30 s, non-zero, with a reason;
#  - a quote in the scenario's name and file name, and a 60 ms camera blackout that ends
#    READY: metrics.json is valid JSON, names the scenario, lists the blackout's events;
#  - a commented-out [fault.1] does not excuse a SAFE; a fault before RUN is not a pass
#    (0 RUN cycles); --out beyond 1000 characters is refused.
set -u
RUN=${LINDY_RUN:-build/bin/lindy-run}
FORGE=build/test/tools/lcm-forge
OUT=$(mktemp -d /tmp/lindy-supervise-test.XXXXXX)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
bg=()
cleanup() {
    for p in "${bg[@]}"; do kill -9 "$p" 2>/dev/null; done
    [ $fail -eq 0 ] && rm -rf "$OUT"
}
trap cleanup EXIT
ok() { echo "ok   supervise $1"; pass=$((pass + 1)); }
ko() { echo "FAIL supervise $1"; fail=$((fail + 1)); }
for b in "$RUN" "$FORGE"; do
    [ -x "$b" ] || { echo "supervise: $b missing (make build)"; echo "supervise: 0 passed, 1 failed"; exit 1; }
done
now() { date +%s.%N; }
elapsed() { "$PY" -c 'import sys; print("%.2f" % (float(sys.argv[2]) - float(sys.argv[1])))' "$1" "$2"; }
le() { "$PY" -c 'import sys; sys.exit(0 if float(sys.argv[1]) <= float(sys.argv[2]) else 1)' "$1" "$2"; }
# Python condition on metrics.json (m) and ctl.json (c, {} when missing); strict JSON: NaN refused.
check() {
    "$PY" - "$1" "$2" <<'PYEOF'
import json, os, sys
def strict(path):
    with open(path) as f:
        return json.load(f, parse_constant=lambda s: (_ for _ in ()).throw(ValueError("non-JSON constant " + s)))
try:
    m = strict(sys.argv[1])
    cp = os.path.join(os.path.dirname(sys.argv[1]), "ctl.json")
    c = strict(cp) if os.path.exists(cp) else {}
except ValueError as e:
    print("    invalid JSON: %s" % e)
    sys.exit(1)
rej = lambda who, ch: sum(m["rejected_by"][who].get(ch, {}).values())
ok = eval("(" + sys.argv[2] + "\n)", {}, {"m": m, "c": c, "rej": rej, "f": m["faults"], "v": m["verdict"]})
if not ok:
    print("    verdict %s; final %s; rejected %s; events %s" % (m["verdict"], m["final_state"], m["rejected_by"], m["events"][:4]))
sys.exit(0 if ok else 1)
PYEOF
}
# start NAME SCENARIO [args]: lindy-run in the background (stderr lines time-stamped into
# NAME.err), RUNNER its pid; waits until both children run (CTL, PLANT, URL).
start() {
    local name=$1 scen=$2; shift 2
    "$RUN" "$scen" --bus loopback --out "$OUT/$name" --quiet --no-plots "$@" >"$OUT/$name.log" \
        2> >(while IFS= read -r l; do echo "$(date +%s.%N) $l"; done >"$OUT/$name.err") &
    RUNNER=$!
    bg+=("$RUNNER")
    CTL=""; PLANT=""; URL=""
    for _ in $(seq 1 250); do
        for p in $(pgrep -P "$RUNNER" 2>/dev/null); do
            case "$(cat /proc/"$p"/comm 2>/dev/null)" in
            lindy-ctl) CTL=$p ;;
            lindy-plant) PLANT=$p ;;
            esac
        done
        [ -n "$CTL" ] && [ -n "$PLANT" ] && break
        sleep 0.02
    done
    [ -n "$CTL" ] && URL=$(tr '\0' '\n' </proc/"$CTL"/cmdline | grep -A1 -x -- --lcm-url | tail -1)
}
# wait_exit SECONDS: waits for RUNNER; RC its status (124 when it outlived SECONDS, then killed).
wait_exit() {
    local end=$(( $(date +%s) + $1 ))
    while kill -0 "$RUNNER" 2>/dev/null && [ "$(date +%s)" -le $end ]; do sleep 0.02; done
    if kill -0 "$RUNNER" 2>/dev/null; then kill -9 "$RUNNER"; wait "$RUNNER" 2>/dev/null; RC=124; return; fi
    wait "$RUNNER"; RC=$?
}
# The children of the last start that still run (reaped zombies and reused pids aside).
left() {
    local p
    for p in $CTL $PLANT; do
        case "$(cat /proc/"$p"/comm 2>/dev/null)" in
        lindy-ctl | lindy-plant) [ "$(cut -d' ' -f3 /proc/"$p"/stat 2>/dev/null)" = Z ] || printf '%s ' "$p" ;;
        esac
    done
}
long=$OUT/long.ini   # the thesis circle for 8 s: still running when the cases below strike
sed 's/^duration_s = .*/duration_s = 8.0/' scenarios/circle-2mps.ini >"$long"

#---------------------------------------------------------------- forged messages
start forge scenarios/circle-2mps.ini
if [ -z "$URL" ]; then ko "forge: the run's LCM URL not found"; else
    sleep 0.8
    f=()
    "$FORGE" "$URL" frame $((1 << 62)) --count 20 --every-ms 20 & f+=($!)
    "$FORGE" "$URL" frame-random --count 20 --every-ms 20 & f+=($!)
    "$FORGE" "$URL" frame-nan --count 5 --every-ms 50 & f+=($!)
    "$FORGE" "$URL" telemetry $((1 << 62)) --count 3 & f+=($!)
    "$FORGE" "$URL" telemetry 100000 --count 3 & f+=($!)
    "$FORGE" "$URL" telemetry 5 --count 3 & f+=($!)
    "$FORGE" "$URL" telemetry 1450 --count 3 & f+=($!)
    "$FORGE" "$URL" telemetry-nan 1400 --count 3 & f+=($!)
    "$FORGE" "$URL" truth $((1 << 62)) --count 3 & f+=($!)
    "$FORGE" "$URL" truth-nan 1350 --count 3 & f+=($!)
    "$FORGE" "$URL" truth-rot 1300 --count 3 & f+=($!)
    "$FORGE" "$URL" rig $((1 << 62)) --count 3 & f+=($!)
    "$FORGE" "$URL" request $((1 << 62)) --count 3 & f+=($!)
    for ch in LINDY_ROI_FRAME LINDY_CTL_TELEMETRY LINDY_GROUND_TRUTH LINDY_ROI_REQUEST; do
        "$FORGE" "$URL" "alien:$ch" --count 2 & f+=($!)
    done
    wait "${f[@]}"
    wait_exit 60
    if [ $RC -ne 0 ]; then ko "forge: lindy-run exited $RC"; tail -3 "$OUT/forge.log"
    elif check "$OUT/forge/metrics.json" '
        m["final_state"] == "READY" and v["exit"] == 0 and c["final_state"] == "READY" and not f
        and m["lost_messages"] == {"ground_truth": 0, "telemetry": 0} and m["nonfinite"] == []
        and m["rejected_by"]["lindy-ctl"]["LINDY_ROI_FRAME"].get("unknown", 0) >= 1
        and m["rejected_by"]["lindy-ctl"]["LINDY_ROI_FRAME"].get("malformed", 0) >= 1
        and rej("lindy-ctl", "LINDY_RIG_IO") >= 3 and rej("lindy-ctl", "LINDY_GROUND_TRUTH") >= 3
        and m["rejected_by"]["lindy-run"]["LINDY_GROUND_TRUTH"].get("seq", 0) >= 3
        and m["rejected_by"]["lindy-run"]["LINDY_GROUND_TRUTH"].get("nonfinite", 0) >= 1
        and m["rejected_by"]["lindy-run"]["LINDY_GROUND_TRUTH"].get("range", 0) >= 1
        and m["rejected_by"]["lindy-run"]["LINDY_CTL_TELEMETRY"].get("seq", 0) >= 6
        and m["rejected_by"]["lindy-run"]["LINDY_CTL_TELEMETRY"].get("conflict", 0) >= 2
        and rej("lindy-run", "LINDY_CTL_TELEMETRY") >= 12
        and m["rejected_by"]["lindy-plant"]["LINDY_ROI_REQUEST"].get("seq", 0) >= 3
        and m["rejected_by"]["lindy-run"]["LINDY_ROI_REQUEST"].get("seq", 0) >= 3
        and m["rejected_by"]["lindy-run"]["LINDY_ROI_FRAME"].get("seq", 0) >= 20
        and m["rejected_by"]["lindy-plant"]["LINDY_ROI_REQUEST"].get("decode", 0) == 2
        and m["rejected_by"]["lindy-ctl"]["LINDY_ROI_FRAME"].get("decode", 0) == 2
        and m["rejected"]["LINDY_GROUND_TRUTH"].get("decode", 0) == 4
        and m["rejected"]["LINDY_CTL_TELEMETRY"].get("decode", 0) == 2
        and sum(m["rejected"]["LINDY_GROUND_TRUTH"].values()) >= 6
        and any(e["kind"] == "frame_refused" for e in m["events"])'
    then ok "forged frames, telemetry, truth, rig and request messages: READY, each refused and counted"
    else ko "forge: metrics"; fi
fi

#---------------------------------------------------------------- kill -9 of lindy-run
start k9run "$long"
sleep 1.0
kill -9 "$RUNNER"; wait "$RUNNER" 2>/dev/null
sleep 2
l=$(left)
if [ -z "$CTL" ]; then ko "kill -9 lindy-run: the run did not start"
elif [ -n "$l" ]; then ko "kill -9 lindy-run: still running 2 s later: $l"; kill -9 $l 2>/dev/null
else ok "kill -9 of lindy-run: nothing left 2 s later"; fi

#---------------------------------------------------------------- kill -9 of lindy-plant
start k9plant "$long"
sleep 1.5
t0=$(now)
kill -9 "$PLANT"
wait_exit 10
dt=$(elapsed "$t0" "$(now)")
if [ $RC -ne 2 ] || ! le "$dt" 3; then ko "kill -9 lindy-plant: exit $RC after $dt s (expected 2 within 3 s)"
elif check "$OUT/k9plant/metrics.json" '
    "lindy-plant was killed by signal 9" in v["reason"] and m["final_state"] != "RUN"
    and any(x["kind"] == "plant" for x in c["faults"])'
then ok "kill -9 of lindy-plant: named, exit 2 after $dt s, lindy-ctl saw the plant gone"
else ko "kill -9 lindy-plant: verdict"; fi
[ -z "$(left)" ] || ko "kill -9 lindy-plant: processes left: $(left)"

#---------------------------------------------------------------- lindy-ctl alone, its plant gone
# The plant's run (0.6 s) ends long before the controller's: lindy-ctl, with no lindy-run to
# stop it, must end on its own with the fault "plant", not wait 3 s a cycle for ever.
port=$((20000 + $$ % 6000))
aurl="udpm://239.255.77.$(($$ % 200 + 20)):$port?ttl=0"
abus="loopback:239.254.77.$(($$ % 200 + 20)):$port"
mkdir -p "$OUT/alone"
build/bin/lindy-plant --config scenarios/circle-2mps.ini --source can --camera on --can-bus "$abus" --lcm-url "$aurl" \
    --mode lockstep --seed 1 --duration 0.6 --quiet 2>"$OUT/alone/plant.log" &
aplant=$!
bg+=("$aplant")
build/bin/lindy-ctl scenarios/circle-2mps.ini --bus "$abus" --lcm-url "$aurl" --lockstep --out "$OUT/alone" --quiet \
    2>"$OUT/alone/ctl.log" &
RUNNER=$!
bg+=("$RUNNER")
wait "$aplant"; prc=$?
t0=$(now)
wait_exit 15
dt=$(elapsed "$t0" "$(now)")
if [ $prc -ne 0 ] || [ $RC -ne 2 ] || ! le "$dt" 5; then ko "lindy-ctl alone: plant exit $prc, lindy-ctl exit $RC after $dt s (expected 0, then 2 within 5 s)"
elif "$PY" -c 'import json, sys; c = json.load(open(sys.argv[1])); sys.exit(0 if any(f["kind"] == "plant" for f in c["faults"]) and 295 <= c["cycles"] <= 320 else 1)' \
    "$OUT/alone/ctl.json"; then ok "lindy-ctl alone: the plant's end noticed after $dt s (fault plant)"
else ko "lindy-ctl alone: no fault plant in ctl.json"; fi

#---------------------------------------------------------------- stalls
stall() { # NAME WHO(ctl|plant)
    start "$1" "$long"
    sleep 1.5
    local pid=$CTL; [ "$2" = plant ] && pid=$PLANT
    local t0; t0=$(now)
    kill -STOP "$pid"
    wait_exit 15
    local named; named=$(grep -m1 "lindy-$2 stalled" "$OUT/$1.err" | cut -d' ' -f1)
    local dt=""; [ -n "$named" ] && dt=$(elapsed "$t0" "$named")
    if [ $RC -ne 2 ] || [ -z "$dt" ] || ! le "$dt" 2; then
        ko "$1: exit $RC, named after '${dt:-never}' s (expected 2, within 2 s)"; tail -2 "$OUT/$1.err"
    elif check "$OUT/$1/metrics.json" "v['outcome'] == 'stalled' and v['reason'].startswith('lindy-$2 stalled')"
    then ok "stopped lindy-$2: named after $dt s, exit 2"
    else ko "$1: verdict"; fi
    local l; l=$(left); [ -z "$l" ] || { ko "$1: processes left: $l"; kill -9 $l 2>/dev/null; }
}
stall stall_ctl ctl
stall stall_plant plant

#---------------------------------------------------------------- SIGINT
start sigint "$long"
sleep 1.5
kill -INT "$RUNNER"
wait_exit 10
if [ $RC -ne 2 ]; then ko "SIGINT: exit $RC, expected 2"
elif grep -q interrupted "$OUT/sigint.err" && check "$OUT/sigint/metrics.json" '
    v["outcome"] == "interrupted" and c["final_state"] == "SAFE" and c["faults"][0]["kind"] == "operator"'
then ok "SIGINT: interrupted, the robot stopped (SAFE), exit 2"
else ko "SIGINT: verdict"; fi
[ -z "$(left)" ] || ko "SIGINT: processes left: $(left)"

#---------------------------------------------------------------- a trajectory that cannot start
# 1.5 m below home with duration_s < 3: the plant's run used to end first, and lindy-run waited
# for a controller that waited 3 s a cycle (about 27 min).
cat >"$OUT/unstartable.ini" <<'EOF'
[scenario]
name = unstartable
duration_s = 2.0

[trajectory]
type = circle
size_m = 0.1
planes = xy
offset_m = 0 0 -1.5
peak_speed_mps = 0.5
peak_accel_mps2 = 10
EOF
t0=$(now)
timeout -s KILL 60 "$RUN" "$OUT/unstartable.ini" --bus loopback --out "$OUT/unstartable" --quiet --no-plots \
    >"$OUT/unstartable.log" 2>&1
rc=$?
dt=$(elapsed "$t0" "$(now)")
if [ $rc -eq 0 ] || [ $rc -eq 137 ] || ! le "$dt" 30; then ko "unstartable trajectory: exit $rc after $dt s"
elif [ $rc -eq 2 ] && ! check "$OUT/unstartable/metrics.json" 'v["exit"] == 2 and len(v["reason"]) > 20'; then
    ko "unstartable trajectory: no reason in metrics.json"
elif ! grep -q "lindy-run: ." "$OUT/unstartable.log"; then ko "unstartable trajectory: no reason printed"
else ok "unstartable trajectory: ends after $dt s, exit $rc: $(grep -m1 'lindy-run: ' "$OUT/unstartable.log" | cut -c1-110)"; fi

#---------------------------------------------------------------- names, and a blackout ridden through
q="$OUT/black\"out'60.ini"
sed -e 's/^duration_s = 0.5/duration_s = 0.06/' -e 's/^name = .*/name = a "quoted" \\ name/' \
    scenarios/fault-camera_blackout.ini >"$q"
qd="$OUT/quo'ted"   # and in the output directory, which the plots are made in
if ! "$RUN" "$q" --bus loopback --out "$qd" --quiet >"$OUT/quoted.log" 2>&1; then
    ko "quoted names: lindy-run exited non-zero"; tail -3 "$OUT/quoted.log"
else
    check "$qd/metrics.json" '"\"" in m["scenario"] and m["scenario_file"].endswith("black\"out'"'"'60.ini")
        and m["scenario_name"] == "a \"quoted\" \\ name"' &&
        ok "a quote in the scenario's name and file name: valid JSON" || ko "quoted names: metrics"
    check "$qd/metrics.json" '
        m["final_state"] == "READY" and not f and v["exit"] == 0 and
        [e for e in m["events"] if e["kind"] == "degraded" and 0.8 <= e["start_s"] < e["end_s"] < 0.95 and e["count"] > 5] and
        [e for e in m["events"] if e["kind"] == "frame_missed" and abs(e["start_s"] - 0.8) < 0.01]' &&
        ok "a 60 ms camera blackout that ends READY is listed in events" || ko "blackout: events"
    head -c 8 "$qd/errors.png" 2>/dev/null | grep -q PNG && pass=$((pass + 1)) || ko "blackout: errors.png missing"
fi

#---------------------------------------------------------------- verdicts
# An unexpected SAFE (a tracking bound no run can hold) with a commented-out [fault.1]: still a failure.
{ sed '/^\[controller\]/a track_err_max_m = 0.00001' scenarios/circle-2mps.ini; printf '\n; [fault.1]\n; kind = drive_fault\n'; } \
    >"$OUT/commented.ini"
"$RUN" "$OUT/commented.ini" --bus loopback --out "$OUT/commented" --quiet --no-plots >"$OUT/commented.log" 2>&1; rc=$?
if [ $rc -eq 2 ] && check "$OUT/commented/metrics.json" 'm["final_state"] == "SAFE" and "without an injected fault" in v["reason"]'
then ok "a commented-out [fault.1] does not excuse a SAFE"
else ko "commented-out fault: exit $rc"; fi
# A drive fault before the trajectory starts: SAFE as injected, but nothing was tracked.
sed 's/^at_s = .*/at_s = 0.05/' scenarios/fault-drive_fault.ini >"$OUT/early.ini"
"$RUN" "$OUT/early.ini" --bus loopback --out "$OUT/early" --quiet --no-plots >"$OUT/early.log" 2>&1; rc=$?
if [ $rc -eq 2 ] && check "$OUT/early/metrics.json" 'c["run_cycles"] == 0 and "never reached RUN" in v["reason"]' &&
    grep -q "no cycle in RUN" "$OUT/early.log"; then ok "0 cycles in RUN: said, exit 2"
else ko "0 RUN cycles: exit $rc"; fi
longout=$OUT/$(head -c 1001 /dev/zero | tr '\0' d)
"$RUN" scenarios/circle-2mps.ini --out "$longout" --quiet >"$OUT/longout.log" 2>&1; rc=$?
if [ $rc -eq 1 ] && grep -q -- "--out: too long" "$OUT/longout.log" && [ ! -e "$longout" ] && [ ! -e "${longout:0:1023}" ]
then ok "--out beyond 1000 characters refused"
else ko "--out too long: exit $rc"; fi

echo "supervise: $pass passed, $fail failed"
[ $fail -eq 0 ]
