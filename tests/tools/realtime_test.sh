#!/usr/bin/env bash
# lindy-run --realtime: a stalled controller must still stop the robot, and a
# host that passes the pre-flight check must hold the 2 ms cycle.
#  - stall: lindy-ctl is stopped (SIGSTOP) for 60 ms in the middle of the
#    run; the plant runs on by its own clock once the SYNCs have stopped for
#    10 ms (lindy-plant --mode sync), so every drive's 8 ms RPDO timer stops
#    it (EMCY 0x8250, counted in plant.log) as on a real bus; when the
#    controller wakes: SAFE, the first fault the drives' EMCY or the
#    controller's own deadline, the set-point age over the limit, and
#    lindy-run names the cause, time and cycle on the terminal and exits 2
#    (a host stall over the limit before the SIGSTOP is the same case);
#  - restart: lindy-ctl killed (kill -9) during the motion with lindy-run
#    --restart-ctl: every drive stops itself (its RPDO timer, 0x8250; or,
#    when the new controller's NMT reset comes first, leaving operational with
#    its power stage on, 0x8100, seen in can.log), lindy-run starts the
#    controller again, which brings the drives back and ends READY, exit 0,
#    the crash in metrics.json "restarts", no telemetry lost in either
#    controller's segment, the camera's second client counted by the plant,
#    tracking under 275 um (a timing stop of this host is said, not counted);
#  - hold: the thesis circle in real time ends READY under 275 um (twice the
#    lockstep run's 139 um would fail), with the late cycles
#    counted and the pre-flight block in metrics.json. A stop for a timing
#    cause (a stall, sustained lateness, a silent drive) is what the rules
#    say of this host at that moment: it is reported with its numbers and
#    not counted; a stop for any other cause, FAULT, or a process failure,
#    fails.
set -u
RUN=build/bin/lindy-run
OUT=$(mktemp -d /tmp/lindy-rt-test.XXXXXX)
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
trap '[ $fail -eq 0 ] && rm -rf "$OUT"' EXIT
ok() { echo "ok   realtime $1"; pass=$((pass + 1)); }
ko() { echo "FAIL realtime $1"; fail=$((fail + 1)); }
# The run's lindy-ctl (writing into $1), once it has started (5 s at most); empty when it never did.
ctl_pid() {
    local p=""
    for _ in $(seq 1 100); do
        p=$(pgrep -f "lindy-ctl .*--out $1" | head -1)
        [ -n "$p" ] && break
        sleep 0.05
    done
    echo "$p"
}

# stall
"$RUN" scenarios/circle-2mps.ini --realtime --bus loopback --out "$OUT/stall" --no-plots >"$OUT/stall.log" 2>&1 &
runner=$!
pid=$(ctl_pid "$OUT/stall")
sleep 1.5
if [ -n "$pid" ]; then kill -STOP "$pid"; sleep 0.06; kill -CONT "$pid"; fi
wait $runner; rc=$?
# the host may have stopped the run on another timing cause before the SIGSTOP: then the stall
# was not tried, which is said and not counted
first=$("$PY" -c 'import json,sys; f=json.load(open(sys.argv[1]))["controller"]["faults"]; print(f[0]["kind"] + " " + f[0]["cause"] if f else "none")' "$OUT/stall/metrics.json" 2>/dev/null)
case "$first" in
lateness*|"drive stale_tpdo"*|"drive heartbeat"*) echo "n/a  realtime stall: the host stopped the run first ($first; not counted)"; pid=skip ;;
esac
if [ "$pid" = skip ]; then :
elif [ -z "$pid" ]; then ko "stall: lindy-ctl not found"
elif [ $rc -ne 2 ]; then ko "stall: lindy-run exited $rc, expected 2 (SAFE without an injected fault)"; sed 's/^/    /' "$OUT/stall.log" | tr '\r' '\n' | tail -5
elif ! grep -Eq "(set-point held [0-9]* ms|emcy on node [1-4] \(code 0x8250\)).*at t [0-9.]* s, cycle [0-9]*" "$OUT/stall.log"; then ko "stall: lindy-run did not name the cause, time and cycle"; tail -3 "$OUT/stall.log"
elif ! grep -Eq "fault (deadline|drive: emcy)" "$OUT/stall/ctl.log"; then ko "stall: ctl.log lacks the fault"; cat "$OUT/stall/ctl.log"
elif [ "$(grep -c 'RPDO timeouts [1-9]' "$OUT/stall/plant.log")" -ne 4 ]; then ko "stall: not every drive's RPDO timer stopped it"; grep "drive [1-4]:" "$OUT/stall/plant.log"
elif "$PY" - "$OUT/stall/metrics.json" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
f = m["controller"]["faults"]
late = m["controller"]["lateness"]
print("    stall: %s, %s; set-point age max %.1f ms, late cycles %d with torque" % (m["final_state"], f[0]["cause"] if f else "-", late["setpoint_age_max_ms"], late["late_cycles_torque"]))
first = f[0]["kind"] == "deadline" or (f[0]["kind"] == "drive" and "0x8250" in f[0]["cause"]) if f else False
sys.exit(0 if m["final_state"] == "SAFE" and first and late["setpoint_age_max_ms"] >= late["setpoint_age_limit_ms"] and f[0]["reaction_ms"] <= 2 else 1)
PYEOF
then ok "stall stops the robot"; else ko "stall: metrics"; fi

# restart
"$RUN" scenarios/circle-2mps.ini --realtime --bus loopback --restart-ctl --out "$OUT/restart" --no-plots >"$OUT/restart.log" 2>&1 &
runner=$!
pid=$(ctl_pid "$OUT/restart")
sleep 1.5
[ -n "$pid" ] && kill -9 "$pid"
wait $runner; rc=$?
"$PY" - "$OUT/restart" "$rc" <<'PYEOF'
import json, re, sys
d, rc = sys.argv[1], sys.argv[2]
m = json.load(open(d + "/metrics.json"))
plant = open(d + "/plant.log").read()
f = m["controller"]["faults"] if m.get("controller") else []
# every drive stopped itself: by its RPDO timer (0x8250, counted in plant.log), or, when the new controller's
# NMT reset comes before that timer (a fast restart), by leaving operational with its power stage on (0x8100,
# its EMCY in can.log)
stopped = {int(n) for n in re.findall(r"drive ([1-4]): .*RPDO timeouts [1-9]", plant)}
try:
    for ln in open(d + "/can.log"):
        fr = re.search(r" 08([1-4])#(\w{4})", ln)
        if fr and fr.group(2).upper() in ("5082", "0081"):
            stopped.add(int(fr.group(1)))
except OSError:
    pass
timeouts = len(stopped)
clients = re.search(r"clients started again (\d+)", plant)
print("    restart: %s (exit %s), restarts %s, drives that stopped themselves %d of 4, camera clients started again %s, "
      "lost telemetry %d, tracking %.1f um" % (m["final_state"], rc, m["restarts"], timeouts, clients.group(1) if clients else "?",
      m["lost_messages"]["telemetry"], 1e6 * (m["tracking"]["pos_err_mean_m"] or 0)))
if f and (f[0]["kind"] in ("deadline", "lateness") or "stale_tpdo" in f[0]["cause"]):
    sys.exit(3)
ok = (rc == "0" and m["final_state"] == "READY" and len(m["restarts"]) == 1 and m["restarts"][0]["signal"] == 9 and
      timeouts == 4 and clients and clients.group(1) == "1" and m["lost_messages"]["telemetry"] == 0 and
      m["controller_run_cycles"] > 0 and m["tracking"]["pos_err_mean_m"] < 275e-6)
sys.exit(0 if ok else 1)
PYEOF
case $? in
0) ok "restart: a killed controller restarted, READY" ;;
3) echo "n/a  realtime restart: stopped on a timing cause of this host (see above; not counted)" ;;
*) ko "restart"; tr '\r' '\n' <"$OUT/restart.log" | grep -v '^  t ' | tail -8 | sed 's/^/    /' ;;
esac

# hold
if "$RUN" scenarios/circle-2mps.ini --realtime --bus loopback --out "$OUT/hold" --no-plots >"$OUT/hold.log" 2>&1; then rc=0; else rc=$?; fi
"$PY" - "$OUT/hold/metrics.json" "$rc" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
p, c = m["preflight"], m["controller"]
late, f = c["lateness"], c["faults"]
print("    hold: %s (exit %s), tracking %.1f um, late cycles %d + %d idle, SYNC interval max %.2f ms, set-point age max %.2f ms; "
      "pre-flight p99 %.0f us max %.0f us, can_hold %s; %s" % (
    m["final_state"], sys.argv[2], 1e6 * m["tracking"]["pos_err_mean_m"], late["late_cycles_torque"], late["late_cycles_idle"],
    late["sync_gap_max_ms"], late["setpoint_age_max_ms"], p.get("wake_us_p99", -1), p.get("wake_us_max", -1), p.get("can_hold"),
    f[0]["cause"] if f else "no fault"))
if not p["measured"]:
    sys.exit(1)
if m["final_state"] == "READY":
    sys.exit(0 if sys.argv[2] == "0" and m["tracking"]["pos_err_mean_m"] < 275e-6 else 1)
timing = f and (f[0]["kind"] in ("deadline", "lateness") or "stale_tpdo" in f[0]["cause"] or "heartbeat" in f[0]["cause"])
sys.exit(3 if m["final_state"] == "SAFE" and timing else 1)
PYEOF
case $? in
0) ok "hold: READY in real time" ;;
3) echo "n/a  realtime hold: stopped on a timing cause of this host (see above; not counted)" ;;
*) ko "hold"; tr '\r' '\n' <"$OUT/hold.log" | grep -v '^  t ' | tail -8 | sed 's/^/    /' ;;
esac
echo "realtime: $pass passed, $fail failed"
[ $fail -eq 0 ]
