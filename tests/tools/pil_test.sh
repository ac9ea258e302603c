#!/usr/bin/env bash
# Processor in the loop (README "Processor in the loop"): lindy-run --pil
# cortex-m7 in lockstep. The thesis circle on the emulated M7 against its
# figures and against the same run on the host; the edge-space law and the
# NaN fault through the target; every failure of the link (a reply with a bad
# CRC, no reply, the target gone, a request the target refuses, a parameter
# set it does not have) as a controlled stop with its cause; refused options;
# no allocation in lindy-ctl's cycle with the link. Arguments: the wire
# protocol's unit-test programs, run first.
# Needs make pil (make test-pil builds it and the unit tests).
set -u
RUN=build/bin/lindy-run
OUT=$(mktemp -d /tmp/lindy-pil-test.XXXXXX)
trap '[ $fail -eq 0 ] && rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   pil $1"; pass=$((pass + 1)); }
ko() { echo "FAIL pil $1"; fail=$((fail + 1)); }
t_start=$(date +%s)

for t in "$@"; do
    if "$t" >"$OUT/unit.log" 2>&1; then ok "unit $t"; else ko "unit $t"; sed 's/^/    /' "$OUT/unit.log" | tail -20; fi
done

# check NAME EXPECTED-EXIT SCENARIO PYTHON-CONDITION [lindy-run args]: the run's exit status and
# the condition on metrics.json (m, its pil block p, the faults f, the telemetry rows rows)
check() {
    local name=$1 want=$2 scen=$3 cond=$4; shift 4
    "$RUN" "$scen" --lockstep --bus loopback --out "$OUT/$name" --quiet --no-plots "$@" >"$OUT/$name.log" 2>&1
    local rc=$?
    if [ $rc -ne "$want" ]; then
        ko "$name: lindy-run exited $rc, expected $want"; sed 's/^/    /' "$OUT/$name.log" | tail -8
        tail -5 "$OUT/$name/ctl.log" 2>/dev/null | sed 's/^/    ctl: /'
        return
    fi
    if "$PY" - "$OUT/$name" "$cond" <<'PYEOF'
import csv, json, sys
d = sys.argv[1]
m = json.load(open(d + "/metrics.json"))
p = m.get("pil", {})
rows = list(csv.DictReader(open(d + "/run.csv")))
ok = eval(sys.argv[2], {}, {"m": m, "p": p, "f": m["faults"], "rows": rows})
print("    %-18s %-6s cycles %s, on the target %s, instr p50 %s max %s, |dtau| %s Nm, |dpose| %s m %s rad, "
      "state diffs %s%s" % (m["scenario"], m["final_state"], m["cycles"], p.get("cycles"), p.get("instr_per_cycle_p50"),
      p.get("instr_per_cycle_max"), p.get("tau_diff_max_nm"), p.get("pose_diff_max_m"), p.get("pose_diff_max_rad"),
      p.get("state_diff_cycles"), "; " + p["error"] if p.get("failed") else ""))
sys.exit(0 if ok else 1)
PYEOF
    then ok "$name"; else ko "$name: $cond"; fi
}

# The thesis circle. Bounds: the run's own cycle count; the instructions of lindy_cycle_step
# (p50 188,576 and max 210,457 measured: the p50 is held to the 200,000 goal, the max, which
# misses it, to the measured figure plus 5 %); the differences from the host (newlib's libm
# against glibc's) at twice the measured 7.4e-12 Nm, 3.9e-16 m and 5.3e-15 rad, and none in
# the supervisor, the ROI requests or the fits.
check circle 0 scenarios/circle-2mps.ini \
  'm["final_state"] == "READY" and not f and p["cycles"] == m["cycles"] == m["controller"]["cycles"] > 1200 and p["instr_windows"] == p["cycles"] and p["instr_per_cycle_p50"] <= 200000 and p["instr_per_cycle_max"] <= 200000 and 0 < p["stack_used_bytes"] < 16384 and p["tau_diff_max_nm"] < 1.5e-11 and p["pose_diff_max_m"] < 8e-16 and p["pose_diff_max_rad"] < 1.1e-14 and p["state_diff_cycles"] == 0 and p["roi_diff_cycles"] == 0 and p["fit_diff_cycles"] == 0 and p["rc_diff_cycles"] == 0 and p["model_undist_diff"] == 0 and not p["failed"] and not p["errors"] and p["target_exit"] == 0' \
  --pil cortex-m7
# The same run on the host alone: the metrics agree to 6 significant digits (the telemetry,
# 1e-12 Nm apart, does not hash the same).
if "$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/host" --quiet --no-plots >"$OUT/host.log" 2>&1 &&
   "$PY" - "$OUT/circle/metrics.json" "$OUT/host/metrics.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
keys = [("observer", k) for k in a["observer"]] + [("tracking", k) for k in a["tracking"]] + [("idm", "nrmse_max")]
bad = [k for k in keys if abs(a[k[0]][k[1]] - b[k[0]][k[1]]) > 1e-6 * abs(b[k[0]][k[1]]) + 1e-12]
print("    PIL against host: %d metrics compared, %s differ; cycles %d / %d" % (len(keys), bad or "none", a["cycles"], b["cycles"]))
sys.exit(0 if not bad and a["cycles"] == b["cycles"] and a["final_state"] == b["final_state"] else 1)
PYEOF
then ok "circle: the PIL run's metrics are the host run's"; else ko "circle: the PIL run's metrics differ from the host run's"; fi

# The edge-space law (the largest: 331k instructions) carries the measured edges in and out: on
# the observer's edges (the default) it tracks the circle as on the host; on the measured ones
# the target stops the robot where the host does, on the same cause (README, Table 3.5).
sed 's/^space = lcs/space = es\nes_edges = estimate/' scenarios/circle-2mps.ini >"$OUT/circle-es.ini"
check es 0 "$OUT/circle-es.ini" \
  'm["final_state"] == "READY" and p["cycles"] == m["cycles"] and p["tau_diff_max_nm"] < 1.4e-10 and p["state_diff_cycles"] == 0 and not p["failed"]' \
  --pil cortex-m7
sed 's/^space = lcs/space = es\nes_edges = measured/' scenarios/circle-2mps.ini >"$OUT/circle-es-measured.ini"
check es_measured 2 "$OUT/circle-es-measured.ini" \
  'm["final_state"] == "SAFE" and [x["kind"] for x in f] == ["tracking"] and p["cycles"] == m["cycles"] and p["state_diff_cycles"] == 0 and not p["failed"]' \
  --pil cortex-m7
# A NaN in the law's output: the target's guard stops the robot, as the host's does.
check nan_torque 0 scenarios/fault-nan_torque.ini \
  'm["final_state"] == "SAFE" and [x["kind"] for x in f] == ["nonfinite"] and p["cycles"] == m["cycles"] and p["state_diff_cycles"] == 0 and not p["failed"]' \
  --pil cortex-m7

# A failed link at cycle 300: SAFE (lindy-run exits 2: a stop without an injected fault), the
# one fault recorded is the link's, counted under its cause, and every set-point from that
# cycle (t = 0.6 s) on is zero.
stop='m["final_state"] == "SAFE" and [x["kind"] for x in f] == ["pil"] and p["failed"] and p["error_cycle"] == 300 and p["cycles"] == 300 and all(float(r["tau%d_nm" % i]) == 0 for r in rows if float(r["t_s"]) >= 0.6 for i in (1, 2, 3, 4)) and any(float(r["tau1_nm"]) != 0 for r in rows)'
LINDY_PIL_INJECT=corrupt:300 check link_crc 2 scenarios/circle-2mps.ini "$stop"' and p["errors"] == {"crc": 1}' --pil cortex-m7
LINDY_PIL_INJECT=stall:300 check link_timeout 2 scenarios/circle-2mps.ini "$stop"' and p["errors"] == {"timeout": 1}' --pil cortex-m7
LINDY_PIL_INJECT=exit:300 check link_exit 2 scenarios/circle-2mps.ini "$stop"' and p["errors"] == {"channel": 1} and p["target_exit"] == 4 and "status 4" in p["error"]' --pil cortex-m7
LINDY_PIL_INJECT=host-corrupt:300 check link_refused 2 scenarios/circle-2mps.ini "$stop"' and p["errors"] == {"target": 1} and "refused it (crc" in p["error"]' --pil cortex-m7

# A parameter set the image does not have: refused before the drives are touched.
LINDY_PIL_INJECT=host-digest "$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/digest" --quiet --no-plots \
    --pil cortex-m7 >"$OUT/digest.log" 2>&1
rc=$?
if [ $rc -eq 2 ] && grep -q "the target refused the parameter set" "$OUT/digest/ctl.log"; then ok "digest: a different parameter set is refused"
else ko "digest: exit $rc"; tail -3 "$OUT/digest/ctl.log" | sed 's/^/    /'; fi

# The link adds no allocation to lindy-ctl's cycle (the counter of tests/tools/ctl_test.sh).
if LINDY_ALLOC_COUNT_FILE="$OUT/allocs.txt" LINDY_ALLOC_PRELOAD=build/lib/liballoc_count.so \
    "$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/alloc" --quiet --no-plots --pil cortex-m7 \
    >"$OUT/alloc.log" 2>&1 && [ -s "$OUT/allocs.txt" ] && read -r n cycles <"$OUT/allocs.txt" && [ "$n" -eq 0 ] &&
    [ "$cycles" -gt 1000 ]; then
    ok "no allocation in $cycles cycles with the link"
else ko "allocations in the cycle with the link: $(cat "$OUT/allocs.txt" 2>/dev/null || echo 'no count written')"; fi

# Refused options: an unknown target, real time.
"$RUN" scenarios/circle-2mps.ini --pil cortex-m4 >"$OUT/opt1.log" 2>&1; rc1=$?
"$RUN" scenarios/circle-2mps.ini --pil cortex-m7 --realtime >"$OUT/opt2.log" 2>&1; rc2=$?
if [ $rc1 -eq 1 ] && [ $rc2 -eq 1 ] && grep -q "unknown target" "$OUT/opt1.log" && grep -q "lockstep only" "$OUT/opt2.log"; then
    ok "options: unknown target and --realtime refused"
else ko "options: exit $rc1 / $rc2"; fi

echo "pil: $pass passed, $fail failed ($(($(date +%s) - t_start)) s)"
[ $fail -eq 0 ]
