#!/usr/bin/env bash
# lindy-identify (issue 18): the dynamic parameters through the HIL stack,
# on scenarios/identify-payload.ini (masses and inertias off by up to 15 %,
# friction by up to 30 %, an unknown 1 kg payload) with a short excitation
# (12 waypoints, 3 candidates):
#  - it exits 0 and writes params.ini, truth.ini, identify.json,
#    validation.csv and validation.png;
#  - 42 base parameters, the excitation well conditioned (measured 40-45);
#  - on the validation motion the identified set predicts the plant's
#    torques within NRMSE 0.6 % (measured 0.33-0.43 % over seeds 1-5 with
#    the full excitation; the plant's own parameters 0.35-0.45 %), the
#    nominal set at least 5 times worse (measured 7.7-8.9 %); the tool +
#    payload mass is found within 3 % (measured 0.2 %);
#  - params.ini ran the closed loop (lindy-run --params) to READY, its
#    metrics.json's IDM NRMSE that of the identified model, tracking
#    within 1.3 times the exact parameters' mean error (measured 0.87-0.92
#    with the full excitation, seeds 1-5) and far better than the nominal
#    model's (70x);
#  - lindy-ctl and lindy-run refuse a missing params file, an unknown key,
#    a negative mass and a non-finite value with exit 1 and the reason;
#  - lindy-identify refuses a degenerate excitation (no turning of the
#    tool, a tiny box: every candidate degenerate), an unknown
#    [identification] key, a fault section, a missing --out and a --set out
#    of range with exit 1;
#  - without --params the thesis circle's telemetry hash is unchanged.
set -u
BIN=build/bin/lindy-identify
RUN=build/bin/lindy-run
CTL=build/bin/lindy-ctl
OUT=$(mktemp -d /tmp/lindy-identify-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   identify $1"; pass=$((pass + 1)); }
ko() { echo "FAIL identify $1"; fail=$((fail + 1)); }

sed 's/^cutoff_hz = .*/cutoff_hz = 180\npoints = 12\ncandidates = 3/' scenarios/identify-payload.ini >"$OUT/short.ini"
if "$BIN" "$OUT/short.ini" --out "$OUT/id" --quiet >"$OUT/id.log" 2>&1; then
    ok "short excitation: exit 0"
else
    ko "short excitation: exit non-zero"; sed 's/^/    /' "$OUT/id.log"
fi
for f in params.ini truth.ini identify.json validation.csv validation.png; do
    if [ -s "$OUT/id/$f" ]; then ok "writes $f"; else ko "no $f"; fi
done

# check NAME PYTHON-CONDITION: the condition on j (identify.json)
check() {
    if "$PY" - "$OUT/id/identify.json" "$2" <<'PYEOF'
import json, math, sys
j = json.load(open(sys.argv[1]))
p = {x["name"]: x for x in j["parameters"]}
sys.exit(0 if eval(sys.argv[2], {"math": math, "j": j, "p": p}) else 1)
PYEOF
    then ok "$1"; else ko "$1: $2"; fi
}
[ -s "$OUT/id/identify.json" ] && "$PY" - "$OUT/id/identify.json" <<'PYEOF'
import json, sys
j = json.load(open(sys.argv[1]))
v, t = j["validation"], j["tracking"]
print("    cond %.4g, validation NRMSE nominal %.4f identified %.4f truth %.4f, tracking nominal %.1f identified %.1f exact %.1f um"
      % (j["condition_number"], v["nrmse_nominal_max"], v["nrmse_identified_max"], v["nrmse_truth_max"],
         1e6 * t["nominal"]["pos_err_mean_m"], 1e6 * t["identified"]["pos_err_mean_m"], 1e6 * t["exact"]["pos_err_mean_m"]))
PYEOF
check "42 base parameters" 'j["base_parameters"] == 42 and j["parameters_total"] == 93'
check "condition number below 100" '1 < j["condition_number"] < 100'
check "validation NRMSE identified <= 0.6 %" 'j["validation"]["nrmse_identified_max"] <= 0.006'
check "per motor too" 'max(j["validation"]["nrmse_identified"]) <= 0.006 and len(j["validation"]["nrmse_identified"]) == 4'
check "nominal at least 5x worse" 'j["validation"]["nrmse_nominal_max"] >= 5 * j["validation"]["nrmse_identified_max"]'
check "tool + payload mass within 3 %" 'abs(p["tool.M"]["estimate"] + p["payload.M"]["estimate"] - p["tool.M"]["truth"] - p["payload.M"]["truth"]) < 0.03 * (p["tool.M"]["truth"] + p["payload.M"]["truth"])'
check "every estimate within its bounds and finite" 'all(x["estimate"] is not None and x["sd"] is not None for x in j["parameters"]) and all(x["estimate"] >= 0 for x in j["parameters"] if x["name"].split(".")[-1] not in ("MX", "MZ"))'
check "closed loop on params.ini completed" 'j["tracking"]["identified"]["completed"] and j["tracking"]["exact"]["completed"]'
check "tracking within 1.3x the exact parameters'" 'j["tracking"]["ratio_identified_to_exact_mean"] <= 1.3'
check "nominal tracking 5x worse than identified" 'j["tracking"]["nominal"]["pos_err_mean_m"] >= 5 * j["tracking"]["identified"]["pos_err_mean_m"]'

if "$PY" - "$OUT/id/valid-nominal/metrics.json" "$OUT/id/valid-identified/metrics.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(f))["idm"]["nrmse_max"] for f in sys.argv[1:3])
print("    lindy-run's IDM NRMSE: nominal %.4f, --params %.4f" % (a, b))
sys.exit(0 if b <= 0.006 and a >= 5 * b else 1)
PYEOF
then ok "lindy-run --params: metrics.json's IDM NRMSE is the identified model's"; else ko "lindy-run --params: metrics.json's IDM NRMSE"; fi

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
VAL="$OUT/id/validate.ini"
refused "lindy-run: missing params file" "--params: $OUT/none.ini: cannot open" \
    "$RUN" "$VAL" --lockstep --bus loopback --out "$OUT/r1" --quiet --no-plots --params "$OUT/none.ini"
refused "lindy-ctl: missing params file" "--params: $OUT/none.ini: cannot open" "$CTL" "$VAL" --lockstep --bus loopback --params "$OUT/none.ini"
if [ -s "$OUT/id/params.ini" ]; then
    sed '0,/^upper.M = .*/s//upper.M = -1/' "$OUT/id/params.ini" >"$OUT/neg.ini"
    refused "lindy-run: a negative mass" "upper.M = '-1': expected a number in \[0" \
        "$RUN" "$VAL" --lockstep --bus loopback --out "$OUT/r2" --quiet --no-plots --params "$OUT/neg.ini"
    sed '0,/^upper.M = .*/s//upper.M = inf/' "$OUT/id/params.ini" >"$OUT/inf.ini"
    refused "lindy-ctl: a non-finite value" "upper.M = 'inf': expected a finite number" "$CTL" "$VAL" --lockstep --bus loopback --params "$OUT/inf.ini"
    sed '0,/^upper.M = /s//upper.mass = 1\nupper.M = /' "$OUT/id/params.ini" >"$OUT/key.ini"
    refused "lindy-ctl: an unknown key" "upper.mass: unknown key" "$CTL" "$VAL" --lockstep --bus loopback --params "$OUT/key.ini"
    grep -v '^IZZ = ' "$OUT/id/params.ini" >"$OUT/cut.ini"
    refused "lindy-run: a missing key" "missing (every parameter" \
        "$RUN" "$VAL" --lockstep --bus loopback --out "$OUT/r3" --quiet --no-plots --params "$OUT/cut.ini"
fi
sed 's/^cutoff_hz = .*/cutoff_hz = 180\ntheta_frac = 0\nbox_frac = 0.05\ncandidates = 2/' scenarios/identify-payload.ini >"$OUT/degen.ini"
refused "degenerate excitation" "degenerate" "$BIN" "$OUT/degen.ini" --out "$OUT/degen" --quiet
sed 's/^cutoff_hz = .*/cutoff_hz = 180\nexcitation = 3/' scenarios/identify-payload.ini >"$OUT/ukey.ini"
refused "unknown [identification] key" "excitation: unknown key" "$BIN" "$OUT/ukey.ini" --out "$OUT/ukey" --quiet
printf '\n[fault.1]\nkind = drive_fault\nt_s = 1\n' | cat scenarios/identify-payload.ini - >"$OUT/fault.ini"
refused "a fault section" "injects no faults" "$BIN" "$OUT/fault.ini" --out "$OUT/fault" --quiet
refused "without --out" "--out DIR is required" "$BIN" scenarios/identify-payload.ini
refused "--set out of range" "(with --set):.*\[identification\] cutoff_hz = '500'" "$BIN" scenarios/identify-payload.ini --out "$OUT/set" \
    --set identification.cutoff_hz=500

"$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/circle" --quiet --no-plots >/dev/null 2>&1
if grep -q '"telemetry_hash": "83a927df9a98ba2a"' "$OUT/circle/metrics.json" 2>/dev/null; then
    ok "circle-2mps without --params: telemetry hash 83a927df9a98ba2a"
else
    ko "circle-2mps without --params: hash $(grep -o '"telemetry_hash": "[0-9a-f]*"' "$OUT/circle/metrics.json" 2>/dev/null)"
fi

echo "identify: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
