#!/usr/bin/env bash
# lindy-ctl and lindy-run in lockstep: the closed-loop thesis circle against
# the controller goals (a little looser), determinism, the NaN fault reaction,
# zero allocations in the controller's cycle, and refused configurations.
set -u
RUN=build/bin/lindy-run
CTL=build/bin/lindy-ctl
OUT=$(mktemp -d /tmp/lindy-ctl-test.XXXXXX)
trap '[ $fail -eq 0 ] && rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   ctl $1"; pass=$((pass + 1)); }
ko() { echo "FAIL ctl $1"; fail=$((fail + 1)); }

# run NAME SCENARIO PYTHON-CONDITION [lindy-run args]: the run must exit 0 and meet the condition
run() {
    local name=$1 scen=$2 cond=$3; shift 3
    if ! "$RUN" "$scen" --bus loopback --out "$OUT/$name" --quiet "$@" >"$OUT/$name.log" 2>&1; then
        ko "$name: lindy-run exited non-zero"; sed 's/^/    /' "$OUT/$name.log"; tail -5 "$OUT/$name/ctl.log" 2>/dev/null | sed 's/^/    ctl: /'
        return
    fi
    if "$PY" - "$OUT/$name/metrics.json" "$cond" <<'PYEOF'
import json, sys
m = json.load(open(sys.argv[1]))
t, o = m["tracking"], m["observer"]
ok = eval(sys.argv[2], {}, {"m": m, "t": t, "o": o, "f": m["controller"]["faults"]})
print("    %-22s %-6s track %.1f um (max %.1f) %.4f deg  observer %.3f mm  core p50 %.1f us  faults %s" % (
    m["scenario"], m["final_state"], 1e6 * t["pos_err_mean_m"], 1e6 * t["pos_err_max_m"], t["rot_err_mean_deg"],
    1e3 * o["pos_rmse_m"], m["timing"]["core_us_p50"], [x["kind"] for x in m["controller"]["faults"]]))
sys.exit(0 if ok else 1)
PYEOF
    then ok "$name"; else ko "$name: $cond"; fi
}

# The goal case: +-2 px, 100 um geometry, fused observer; goal 200 um / 0.1 deg (measured 112 um,
# 0.014 deg: the bound is the goal, under twice the measured value).
run noise scenarios/circle-2mps-noise.ini \
  'm["final_state"] == "READY" and t["pos_err_mean_m"] < 200e-6 and t["rot_err_mean_deg"] < 0.1 and m["deadline_misses"] == 0 and m["tracking_losses"] == 0 and m["roi_pred_err_px_max"] < 2 and m["lost_messages"]["telemetry"] == 0 and m["run_cycles"] > 700 and not f'
# Motions nobody tuned the lead on (issue 14), with the defaults (fusion = encoders, LCS, the
# model's lead). Bounds under twice the measured seed-1 values (README, "Latency"): tilted
# circle 112 um / 0.022 deg, waypoints 101 um / 0.050 deg; vision only on the tilted circle
# 1.10 mm, READY.
run unseen_tilted scenarios/unseen-circle-tilted.ini \
  'm["final_state"] == "READY" and t["pos_err_mean_m"] < 200e-6 and t["rot_err_mean_deg"] < 0.04 and not f' --no-plots
run unseen_waypoints scenarios/unseen-waypoints.ini \
  'm["final_state"] == "READY" and t["pos_err_mean_m"] < 190e-6 and t["rot_err_mean_deg"] < 0.09 and not f' --no-plots
printf '\n[observer]\nfusion = none\n' | cat scenarios/unseen-circle-tilted.ini - >"$OUT/unseen-tilted-vision.ini"
run unseen_tilted_vision "$OUT/unseen-tilted-vision.ini" \
  'm["final_state"] == "READY" and t["pos_err_mean_m"] < 2000e-6 and not f' --no-plots
# Cells of thesis Table 3.5 (tools/table35.py's scenarios, seed 1; README "Thesis Table 3.5", seeds
# 1-5 there), bounds about 1.3 x the seed-1 value. Vision only, +-2 px, LCS: sequential 1145 um,
# simultaneous 719 um, which must stay below 0.8 x the sequential; fused, no noise, LCS simultaneous
# 99 um (sequential 139 um); ES on the measured edges, fused, no noise, simultaneous: READY at
# 4871 um (sequentially it stops on tracking in every seed); EE with both noises 131 um.
t35() { # name space case observer acquisition condition
    "$PY" tools/table35.py --scenario "$2" "$3" "$4" 1 "$5" >"$OUT/$1.ini" || { ko "$1: table35.py --scenario failed"; return; }
    run "$1" "$OUT/$1.ini" "$6" --no-plots
}
t35 t35_lcs_2px_seq lcs 2px vision sequential 'm["final_state"] == "READY" and t["pos_err_mean_m"] < 1500e-6 and m["tracking_losses"] == 0'
t35 t35_lcs_2px_sim lcs 2px vision simultaneous 'm["final_state"] == "READY" and t["pos_err_mean_m"] < 940e-6 and m["tracking_losses"] == 0 and m["rois"] > 5000'
if "$PY" - "$OUT/t35_lcs_2px_seq/metrics.json" "$OUT/t35_lcs_2px_sim/metrics.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(p))["tracking"]["pos_err_mean_m"] for p in sys.argv[1:3])
print("    LCS +-2 px vision only: sequential %.0f um, simultaneous %.0f um" % (1e6 * a, 1e6 * b))
sys.exit(0 if b < 0.8 * a else 1)
PYEOF
then ok "t35 simultaneous beats sequential"; else ko "t35: simultaneous LCS not < 0.8 x sequential"; fi
t35 t35_lcs_none_sim lcs none fused simultaneous 'm["final_state"] == "READY" and t["pos_err_mean_m"] < 130e-6'
t35 t35_es_none_sim es none fused simultaneous 'm["final_state"] == "READY" and t["pos_err_mean_m"] < 6300e-6 and m["controller"]["edges_measured"] > 700'
t35 t35_ee_both ee 100um+2px vision sequential 'm["final_state"] == "READY" and t["pos_err_mean_m"] < 170e-6 and t["rot_err_mean_deg"] < 0.013'
# The same seed twice: identical telemetry hash, and metrics identical but for the measured times.
run noise2 scenarios/circle-2mps-noise.ini 'm["final_state"] == "READY"' --no-plots
if "$PY" - "$OUT/noise/metrics.json" "$OUT/noise2/metrics.json" <<'PYEOF'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for m in (a, b):
    for k in ("timing", "bus", "log"):  # log: the run's start on the wall clock and the CAN tap's counts
        m.pop(k, None)
    m["controller"].pop("clock", None)
    m["controller"].pop("bus", None)
print("    hashes %s %s" % (a["telemetry_hash"], b["telemetry_hash"]))
sys.exit(0 if a == b else 1)
PYEOF
then ok "determinism"; else ko "determinism: two runs of one seed differ"; fi
# What the files say of themselves: metrics.json's schema, release and units; run.csv's units and state names.
if "$PY" - "$OUT/noise/metrics.json" "$OUT/noise/run.csv" "$(cat VERSION)" <<'PYEOF'
import csv, json, sys
m = json.load(open(sys.argv[1]))
rows = list(csv.DictReader(open(sys.argv[2])))
cols = rows[0].keys()
names = {r["state_name"] for r in rows}
print("    schema %s, lindy %s, git %s, units %s; csv columns %d, states %s" % (
    m.get("schema_version"), m.get("lindy_version"), m.get("git"), sorted(m.get("units", {})), len(cols), sorted(names)))
ok = (m.get("schema_version") == 2 and m.get("lindy_version") == sys.argv[3] and m.get("git") and
      set(m.get("units", {})) >= {"length", "angle", "time", "torque"} and
      {"x_ref_m", "th_rad", "tau1_nm", "edgefit_us", "vvs_us", "ctc_us", "state_name"} <= set(cols) and
      {"INIT", "READY", "RUN"} <= names and all(r["state_name"] != "RUN" or r["state"] == "3" for r in rows))
sys.exit(0 if ok else 1)
PYEOF
then ok "metrics.json and run.csv describe themselves"; else ko "metrics.json or run.csv: schema, units or states missing"; fi
# Plots of the first run.
for p in path3d errors torques jitter roi_pred; do
    if head -c 8 "$OUT/noise/$p.png" 2>/dev/null | grep -q PNG; then pass=$((pass + 1)); else ko "plot $p.png missing"; fi
done
# A NaN in the law: never sent; SAFE within 10 ms of detection, torques within the drives' limits.
run nan scenarios/fault-nan_torque.ini \
  'm["final_state"] == "SAFE" and f and f[0]["kind"] == "nonfinite" and 0 <= f[0]["reaction_ms"] <= 10 and max(m["torque"]["max_abs_nm"]) <= 78' --no-plots
# The injected faults of DESIGN 5, on the plant side where they live: the stops end SAFE within
# 10 ms of detection with the torques within the drives' limits; isolated losses are ridden through.
safe='m["final_state"] == "SAFE" and f and 0 <= f[0]["reaction_ms"] <= 10 and max(m["torque"]["max_abs_nm"]) <= 78'
run drive_fault scenarios/fault-drive_fault.ini "$safe and f[0]['kind'] == 'drive' and 'emcy' in f[0]['cause']" --no-plots
run bus_silence scenarios/fault-bus_silence.ini "$safe and f[0]['kind'] == 'drive' and 'stale_tpdo' in f[0]['cause']" --no-plots
run camera_blackout scenarios/fault-camera_blackout.ini "$safe and f[0]['kind'] == 'camera'" --no-plots
ride='m["final_state"] == "READY" and not f and t["pos_err_mean_m"] < 400e-6'
run can_drop scenarios/fault-can_drop.ini "$ride and m['controller']['drives']['stale_cycles'] > 0" --no-plots
# 5 % of all PDOs lost for 2 s of the thesis circle: READY within twice the loss-free tracking (139 um mean, 280 um max)
run can_drop_long scenarios/fault-can_drop-long.ini \
  "m['final_state'] == 'READY' and not f and t['pos_err_mean_m'] < 278e-6 and t['pos_err_max_m'] < 560e-6 and m['controller']['drives']['stale_cycles'] > 100" --no-plots
run occlusion scenarios/fault-occlusion.ini "$ride and m['tracking_losses'] > 0" --no-plots
run frame_corrupt scenarios/fault-frame_corrupt.ini "$ride and m['controller']['camera']['malformed'] > 0" --no-plots
# The plant's faults of the joints, the platform and the camera's scene (sim/faults_plant.c): a glitch the
# master refuses is ridden through, a severe torque cap and a 200 N push stop on tracking, the occluder is
# ridden through with the observer's worst error 0.25 mm (the clean run's 0.18 mm).
run encoder_glitch scenarios/fault-encoder_glitch.ini "$ride and m['controller']['drives']['rx_malformed'] == 1 and m['controller']['drives']['stale_cycles'] == 1" --no-plots
run torque_saturation scenarios/fault-torque_saturation.ini "$safe and f[0]['kind'] == 'tracking'" --no-plots
run tracking_divergence scenarios/fault-tracking_divergence.ini "$safe and f[0]['kind'] == 'tracking'" --no-plots
run occluder scenarios/fault-occluder.ini "$ride and o['pos_hausdorff_m'] < 0.5e-3" --no-plots
# The same crossing without the gate (gate_px = 0): the occluder's border taken for the rod's edge,
# 1.74 mm; with the gate (default 2 px) 0.25 mm. The re-grab (regrab = on) measured no gain (0.69 mm).
sed 's/^damping = 1e-3/damping = 1e-3\ngate_px = 0/' scenarios/fault-occluder.ini >"$OUT/occluder-nogate.ini"
run occluder_nogate "$OUT/occluder-nogate.ini" "$ride and o['pos_hausdorff_m'] > 1.2e-3" --no-plots
sed 's/^damping = 1e-3/damping = 1e-3\nregrab = on/' scenarios/fault-occluder.ini >"$OUT/occluder-regrab.ini"
run occluder_regrab "$OUT/occluder-regrab.ini" "$ride and m['controller']['regrabs'] > 0 and o['pos_hausdorff_m'] < 1.4e-3" --no-plots
# Zero allocations in the controller's main thread over its steady cycles (counted by a preloaded allocator).
# First the counter itself: a Python program that allocates between the marks must be counted.
if [ -f build/lib/liballoc_count.so ]; then
    LINDY_ALLOC_COUNT_FILE="$OUT/self.txt" LD_PRELOAD=build/lib/liballoc_count.so "$PY" -c '
import ctypes
lib = ctypes.CDLL(None)
lib.lindy_alloc_mark(1, 0)
x = [bytearray(1000) for _ in range(100)]
lib.lindy_alloc_mark(0, 1)' 2>/dev/null
    if [ -s "$OUT/self.txt" ] && read -r n _ <"$OUT/self.txt" && [ "$n" -ge 100 ]; then ok "allocation counter counts ($n)"
    else ko "the allocation counter did not count"; fi
fi
if [ -f build/lib/liballoc_count.so ]; then
    rm -f "$OUT/allocs.txt"
    if LINDY_ALLOC_COUNT_FILE="$OUT/allocs.txt" LINDY_ALLOC_PRELOAD=build/lib/liballoc_count.so \
        "$RUN" scenarios/circle-2mps.ini --bus loopback --out "$OUT/alloc" --quiet --no-plots >"$OUT/alloc.log" 2>&1 &&
        [ -s "$OUT/allocs.txt" ] && read -r n cycles <"$OUT/allocs.txt" && [ "$n" -eq 0 ] && [ "$cycles" -gt 500 ]; then
        ok "no allocation in $cycles cycles"
    else ko "allocations in the cycle: $(cat "$OUT/allocs.txt" 2>/dev/null || echo 'no count written')"; fi
else ko "build/lib/liballoc_count.so missing"; fi
# Refused configurations: exit 1 and the place named.
printf '[controller]\nspace = lcs\nbogus = 1\n' >"$OUT/bad1.ini"
printf '[controller]\nspace = sideways\n' >"$OUT/bad2.ini"
printf '[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0\n' >"$OUT/bad3.ini"
printf '[controller]\nomega_radps = -3\n' >"$OUT/bad4.ini"
printf '[scenario]\nname = x\n[wobble]\nk = 1\n' >"$OUT/bad5.ini"
printf '[controller]\nee_noise_m = 0.001\n' >"$OUT/bad6.ini"
printf '[scenario]\nrobot = quattro\nseeds = 3\n' >"$OUT/bad7.ini"
printf '[controller]\nspace = es\nes_edges = virtual\n' >"$OUT/bad8.ini"
printf '[controller]\nspace = ee\nee_window = 1\n' >"$OUT/bad9.ini"
printf '[controller]\nspace = ee\nee_window = 4.5\n' >"$OUT/bad10.ini"
for b in bad1:3:bogus bad2:2:space bad3::waypoints bad4:2:omega_radps bad5:3:wobble bad6:2:'noise\] ee_noise_m' bad7:3:seeds \
         bad8:3:'es_edges.*measured or estimate' bad9:3:'ee_window.*\[2, 16\]' bad10:3:ee_window; do
    f=${b%%:*}; rest=${b#*:}; line=${rest%%:*}; key=${rest#*:}
    msg=$("$CTL" "$OUT/$f.ini" --bus loopback --quiet 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q "$f.ini:$line" <<<"$msg" && grep -q "$key" <<<"$msg"; then pass=$((pass + 1))
    else ko "$f: rc $rc, message: $msg"; fi
done
if "$RUN" "$OUT/bad1.ini" --bus loopback --out "$OUT/x" --quiet >/dev/null 2>&1; then ko "lindy-run accepted a bad scenario"
else pass=$((pass + 1)); fi
# A scenario means what it says (hal/conf/conf_ini.h), refused by lindy-run before anything starts,
# at the line. A 250-character comment that ends like a key sets nothing (inih split it at 200
# characters and read the tail): the file is refused at line 5, not at the comment's line 3 as a
# second duration_s.
printf '[scenario]\nduration_s = 2\n; %s duration_s = 5\n[controller]\nbogus = 1\n' "$(printf 'x%.0s' $(seq 233))" >"$OUT/long.ini"
printf '[trajectory]\ntype = circle\n  size_m = 0.1\n' >"$OUT/indent.ini"
printf '[scenario]\nduration_s = 2\nseed = 3\nduration_s = 5\n' >"$OUT/dupkey.ini"
printf '[controller]\nspace = lcs\n[scenario]\nseed = 1\n[controller]\nzeta = 1\n' >"$OUT/dupsec.ini"
printf '; nothing but comments\n\n# and a blank line\n' >"$OUT/empty.ini"
printf '[scenario]\nduration_s = 1.5\n[trajectory]\ntype = circle\nsize_m = 0.15\nplanes = xy\n[fault.1]\nkind = camera_blackout\nat_s = 5\n' >"$OUT/latefault.ini"
printf '[scenario]\nduration_s = 1\n[trajectory]\ntype = circle\nsize_m = 10\n' >"$OUT/circle10m.ini"
printf '[trajectory]\ntype = waypoints\nwaypoints = 0 0 0 0; 0 0 -0.3 0\n' >"$OUT/farpoint.ini"
printf '[scenario]\nduration_s = 86400\n' >"$OUT/day.ini"
[ "$(sed -n 3p "$OUT/long.ini" | wc -c)" -gt 250 ] || ko "long.ini: the comment line is not longer than 250 characters"
for b in long:5:bogus indent:3:indented dupkey:4:'given twice (first at line 2)' dupsec:5:'given twice (first at line 1)' \
         empty:1:'no section' latefault:7:'might never fire' circle10m:3:'leaves the workspace at t = ' \
         farpoint:1:'z not in' day:2:'(0, 3600\]'; do
    f=${b%%:*}; rest=${b#*:}; line=${rest%%:*}; want=${rest#*:}
    msg=$("$RUN" "$OUT/$f.ini" --lockstep --bus loopback --out "$OUT/x" --quiet --no-plots 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q "$f.ini:$line: " <<<"$msg" && grep -q -- "$want" <<<"$msg"; then pass=$((pass + 1))
    else ko "$f: lindy-run rc $rc, message: $msg"; fi
done
# The plant's sections are not the controller's: a typo there passes lindy-ctl (it does not read
# them) and is refused by lindy-run, which reads the file for both owners.
printf '[noise]\nmass_frak = 0.1\n' >"$OUT/plant_typo.ini"
msg=$("$CTL" "$OUT/plant_typo.ini" --bus loopback --quiet --calibration /nonexistent 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q "/nonexistent" <<<"$msg"; then pass=$((pass + 1))
else ko "plant_typo: lindy-ctl read the plant's section or took a missing calibration: rc $rc, $msg"; fi
msg=$("$RUN" "$OUT/plant_typo.ini" --bus loopback --out "$OUT/x" --quiet 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q "plant_typo.ini:2" <<<"$msg" && grep -q mass_frak <<<"$msg"; then pass=$((pass + 1))
else ko "plant_typo: lindy-run: rc $rc, $msg"; fi
# Calibration files: the one lindy-run wrote is taken (a READY run above), broken ones are refused.
cal="$OUT/noise/camera.ini"
if [ -s "$cal" ] && grep -q '^rot_row3 = ' "$cal"; then pass=$((pass + 1)); else ko "lindy-run wrote no $cal"; fi
for c in 'missing:s/^fx = .*//:fx\: missing' 'reflection:s/^rot_row3 = \(.*\) \(.*\) \(.*\)/rot_row3 = \1 \2 1/:not a rotation' \
         'twice:s/^cy = \(.*\)/cy = \1\ncy = 3/:given twice' 'range:s/^fy = .*/fy = -5/:fy = '; do
    n=${c%%:*}; rest=${c#*:}; expr=${rest%%:*}; want=${rest#*:}
    sed "$expr" "$cal" >"$OUT/cal_$n.ini"
    msg=$("$CTL" scenarios/circle-2mps.ini --bus loopback --quiet --calibration "$OUT/cal_$n.ini" 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q "$want" <<<"$msg"; then pass=$((pass + 1)); else ko "calibration $n: rc $rc, $msg"; fi
done
if "$RUN" scenarios/circle-2mps.ini --bus sideways --out "$OUT/x" >/dev/null 2>&1; then ko "lindy-run accepted --bus sideways"
else pass=$((pass + 1)); fi
echo "ctl: $pass passed, $fail failed"
[ $fail -eq 0 ]
