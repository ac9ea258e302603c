#!/usr/bin/env bash
# The on-line payload estimate (issue 18 item 5; core/cycle/cycle_payload.h) on
# scenarios/payload-change.ini (the thesis circle played twice, the payload
# 0 -> 1 kg at 2.5 s in RUN), lockstep, seed 1:
#  - payload_est = on: the mass estimate within 10 % of 1 kg from at most
#    0.5 s after the change on (measured 14 ms) and stays there, its final
#    value within 3 % (measured 0.2 %);
#  - tracking: from 0.5 s after the change to the end, the mean error at most
#    150 um with payload_est = on (measured 105 um; payload_est = off 5330 um),
#    in the first 0.5 s at most a twelfth of off's (measured a 23rd: 165
#    against 3811 um); before the change within 1.1 times off's (measured
#    0.97);
#  - ctl.json and metrics.json (its controller) carry payload_est;
#  - lindy-ctl refuses a bad payload_est, payload_lambda, payload_reset_after
#    and payload_delay, and --pil with payload_est = on (the target is built
#    without it), with exit 1 and the reason;
#  - payload_est = off leaves the thesis circle's telemetry hash as it was.
set -u
RUN=build/bin/lindy-run
CTL=build/bin/lindy-ctl
OUT=$(mktemp -d /tmp/lindy-payload-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   payload $1"; pass=$((pass + 1)); }
ko() { echo "FAIL payload $1"; fail=$((fail + 1)); }

SCEN=scenarios/payload-change.ini
sed 's/^payload_est = on/payload_est = off/' "$SCEN" >"$OUT/off.ini"
grep -q '^payload_est = off' "$OUT/off.ini" || ko "the scenario has no payload_est = on to turn off"
for mode in on off; do
    src=$SCEN
    [ "$mode" = off ] && src=$OUT/off.ini
    if "$RUN" "$src" --lockstep --bus loopback --out "$OUT/$mode" --quiet --no-plots >"$OUT/$mode.log" 2>&1; then
        ok "payload_est = $mode: lindy-run exit 0"
    else
        ko "payload_est = $mode: lindy-run failed"; tail -5 "$OUT/$mode.log"
    fi
done

if "$PY" - "$OUT" <<'EOF'
import csv, json, sys
out = sys.argv[1]
TC, TRUTH = 2.5, 1.0
def errors(d):
    rows = [r for r in csv.DictReader(open(f"{out}/{d}/run.csv")) if r['state_name'] == 'RUN']
    e = [(float(r['t_s']), sum((float(r[a + '_ref_m']) - float(r[a + '_m'])) ** 2 for a in 'xyz') ** 0.5) for r in rows]
    mean = lambda lo, hi: sum(v for t, v in e if lo <= t < hi) / max(1, sum(1 for t, v in e if lo <= t < hi))
    return mean(0, TC), mean(TC, TC + 0.5), mean(TC + 0.5, 1e9)
bad = []
on, off = errors('on'), errors('off')
print("tracking mean um, before / 0.5 s after / later: on %.0f %.0f %.0f, off %.0f %.0f %.0f" %
      tuple(1e6 * v for v in on + off))
if not on[2] <= 150e-6: bad.append("on: later mean %.0f um > 150" % (1e6 * on[2]))
if not on[1] <= off[1] / 12: bad.append("on: first 0.5 s %.0f um, not a twelfth of off's %.0f" % (1e6 * on[1], 1e6 * off[1]))
if not on[0] <= 1.1 * off[0]: bad.append("on: before the change %.0f um > 1.1 x off's %.0f" % (1e6 * on[0], 1e6 * off[0]))
c = json.load(open(f"{out}/on/ctl.json"))['payload_est']
m = json.load(open(f"{out}/on/metrics.json"))['controller'].get('payload_est', {})
if not c.get('on') or m.get('mass_kg') != c.get('mass_kg'): bad.append("payload_est missing from ctl.json or metrics.json")
tr = [p for p in c['trace'] if p[0] >= TC]
out_band = [i for i, p in enumerate(tr) if abs(p[1] - TRUTH) > 0.1 * TRUTH]
settle = tr[out_band[-1] + 1][0] - TC if out_band and out_band[-1] + 1 < len(tr) else (0.0 if not out_band else None)
print("mass: final %.4f kg, within 10 %% from %s s after the change" % (c["mass_kg"], "%.3f" % settle if settle is not None else "never"))
if settle is None or settle > 0.5: bad.append("the mass does not settle within 10 %% in 0.5 s (%s)" % settle)
if abs(c['mass_kg'] - TRUTH) > 0.03: bad.append("final mass %.4f kg, off by more than 3 %%" % c['mass_kg'])
if json.load(open(f"{out}/off/ctl.json"))['payload_est'].get('on'): bad.append("off: payload_est on")
for b in bad: print(b)
sys.exit(1 if bad else 0)
EOF
then ok "payload-change: the mass settles, tracking after the change"; else ko "payload-change: estimate or tracking"; fi

# refused keys, exit 1 with the reason
refuse() {
    sed "s/^payload_est = on/$1/" "$SCEN" >"$OUT/bad.ini"
    timeout 20 "$CTL" "$OUT/bad.ini" --bus loopback --quiet >"$OUT/bad.log" 2>&1
    rc=$?
    if [ $rc -eq 1 ] && grep -q "$2" "$OUT/bad.log"; then ok "refuses '$1'"; else ko "'$1': exit $rc: $(head -2 "$OUT/bad.log")"; fi
}
refuse "payload_est = maybe" "payload_est = 'maybe': expected off, on or observe"
refuse "payload_lambda = 0.5" "payload_lambda = '0.5'"
refuse "payload_reset_after = 1.5" "payload_reset_after = '1.5'"
refuse "payload_delay = 9" "payload_delay = '9'"
msg=$(timeout 20 "$CTL" "$SCEN" --bus loopback --quiet --pil cortex-m7 2>&1); rc=$?
if [ $rc -eq 1 ] && echo "$msg" | grep -q "run --pil with payload_est = off"; then ok "refuses --pil with payload_est = on"; else ko "--pil with payload_est = on: exit $rc: $msg"; fi

# off: the thesis circle as it was
if "$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/circle" --quiet --no-plots >"$OUT/circle.log" 2>&1 &&
    grep -q '"telemetry_hash": "83a927df9a98ba2a"' "$OUT/circle/metrics.json"; then
    ok "payload_est off: circle-2mps telemetry hash 83a927df9a98ba2a"
else
    ko "circle-2mps telemetry hash changed: $(grep -o '"telemetry_hash": "[0-9a-f]*"' "$OUT/circle/metrics.json")"
fi

echo "payload: $pass passed, $fail failed"
[ $fail -eq 0 ]
