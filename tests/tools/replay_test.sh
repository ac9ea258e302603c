#!/usr/bin/env bash
# lindy-replay (README "Off-line replay"): a short lockstep lindy-run of the
# thesis circle, then
#  - the replay on an unchanged build and settings reproduces the telemetry's
#    pose and velocity estimate bit for bit, every cycle, with the same fits
#    and ROI windows, and the same observer block as lindy-run's metrics.json;
#  - --set observer.fusion=none and observer.velocity=thesis give another,
#    finite estimate on the same images;
#  - a run with simultaneous acquisition (four windows a cycle) replays bit
#    for bit too;
#  - a missing run dir, a dir without metrics.json, a vanished scenario, a
#    truncated log, a log with a foreign fingerprint (ground truth, CAN frame)
#    or with garbage inside,
#    a sound log without one cycle's telemetry or one frame a cycle took,
#    and a --set outside [observer] are refused with exit 1 and a reason.
set -u
RUN=build/bin/lindy-run
BIN=build/bin/lindy-replay
OUT=$(mktemp -d /tmp/lindy-replay-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   replay $1"; pass=$((pass + 1)); }
ko() { echo "FAIL replay $1"; fail=$((fail + 1)); }

sed 's/^duration_s = .*/duration_s = 0.6/' scenarios/circle-2mps.ini >"$OUT/short.ini"
if ! "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/run" --quiet --no-plots >"$OUT/run.log" 2>&1; then
    ko "lindy-run exited non-zero"; sed 's/^/    /' "$OUT/run.log"
    echo "replay: $pass passed, $fail failed"; exit 1
fi

# replay NAME PYTHON-CONDITION [--set ...]: exit 0 and the condition on m (its metrics.json), live (lindy-run's)
replay() {
    local name=$1 cond=$2; shift 2
    if ! "$BIN" "$OUT/run" --out "$OUT/$name" "$@" >"$OUT/$name.log" 2>&1; then
        ko "$name: lindy-replay exited non-zero"; sed 's/^/    /' "$OUT/$name.log"; return
    fi
    if "$PY" - "$OUT/$name/metrics.json" "$OUT/run/metrics.json" "$cond" <<'PYEOF'
import json, math, sys
m, live = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
r, o = m["replay"], m["observer"]
ok = eval(sys.argv[3], {"math": math, "m": m, "r": r, "o": o, "live": live})
print("    %-24s %s: %d/%d cycles, max diff %.3g, pos RMSE %.4f mm (live %.4f), %.3f s" % (
    " ".join(m["sets"]) or "unchanged", "bit-exact" if r["bit_exact"] else "differs", r["compared"], r["cycles"],
    r["pose_est_max_abs_diff"], 1e3 * o["pos_rmse_m"], 1e3 * m["live_observer"]["pos_rmse_m"], r["wall_s"]))
sys.exit(0 if ok else 1)
PYEOF
    then ok "$name"; else ko "$name: $cond"; fi
}

replay same 'r["bit_exact"] and r["compared"] > 500 and r["cycles_differing"] == 0 and r["pose_est_max_abs_diff"] == 0 and r["frames_fitted"] > 500 and r["window_mismatches"] == 0 and r["windows_compared"] > 500 and o == live["observer"]'
finite='all(math.isfinite(o[k]) for k in ("pos_rmse_m", "pos_hausdorff_m", "rot_rmse_rad", "vel_rmse_mps"))'
replay nofusion "not r[\"bit_exact\"] and r[\"pose_est_max_abs_diff\"] > 0 and $finite and o != m[\"live_observer\"] and o[\"pos_rmse_m\"] < 0.002" --set observer.fusion=none
replay thesisvel "not r[\"bit_exact\"] and r[\"pose_est_max_abs_diff\"] > 0 and $finite and o[\"pos_rmse_m\"] < 0.002" --set observer.velocity=thesis

# Simultaneous acquisition: four windows a cycle, found again in the log by their request; bit-exact
sed 's/^\[observer\]/[observer]\nacquisition = simultaneous/' "$OUT/short.ini" >"$OUT/sim.ini"
if "$RUN" "$OUT/sim.ini" --lockstep --bus loopback --out "$OUT/simrun" --quiet --no-plots >"$OUT/simrun.log" 2>&1 &&
    "$BIN" "$OUT/simrun" --out "$OUT/simrep" >"$OUT/simrep.log" 2>&1 &&
    "$PY" - "$OUT/simrep/metrics.json" <<'PYEOF'
import json, sys
r = json.load(open(sys.argv[1]))["replay"]
print("    simultaneous: %s, %d/%d cycles, %d frames fitted, %d windows compared" % (
    "bit-exact" if r["bit_exact"] else "differs", r["compared"], r["cycles"], r["frames_fitted"], r["windows_compared"]))
sys.exit(0 if r["bit_exact"] and r["frames_fitted"] > 3.5 * r["compared"] and r["windows_compared"] > 3.5 * r["compared"] else 1)
PYEOF
then ok "simultaneous"; else ko "simultaneous: not bit-exact or not four windows a cycle"; sed 's/^/    /' "$OUT/simrep.log"; fi

# refused: DIR MESSAGE-PATTERN [args]
refused() {
    local name=$1 dir=$2 pat=$3; shift 3
    local msg rc
    msg=$("$BIN" "$dir" --out "$OUT/x-$name" "$@" 2>&1); rc=$?
    if [ $rc -eq 1 ] && grep -q -- "$pat" <<<"$msg"; then ok "refuses $name"
    else ko "refuses $name: rc $rc, message: $msg"; fi
}
refused missing "$OUT/nonexistent" "not a directory"
mkdir -p "$OUT/empty"
refused no-metrics "$OUT/empty" "metrics.json: missing"
cp -r "$OUT/run" "$OUT/gone"
sed -i "s|$OUT/short.ini|$OUT/vanished.ini|" "$OUT/gone/metrics.json"
refused no-scenario "$OUT/gone" "vanished.ini: cannot open"
cp -r "$OUT/run" "$OUT/cut"
truncate -s -100 "$OUT/cut/run.lcmlog"
refused truncated "$OUT/cut" "cut short"
cp -r "$OUT/run" "$OUT/fp"
# the first ground truth's fingerprint (after the 28-byte event header and the channel name)
"$PY" -c "
import struct, sys
p = sys.argv[1]; d = bytearray(open(p, 'rb').read()); at = 0
while d[at + 28:at + 28 + 18] != b'LINDY_GROUND_TRUTH':
    at += 28 + sum(struct.unpack('>II', d[at + 20:at + 28]))
d[at + 28 + 18] ^= 0xff; open(p, 'wb').write(d)" "$OUT/fp/run.lcmlog"
refused fingerprint "$OUT/fp" "LINDY_GROUND_TRUTH does not decode (wrong fingerprint"
cp -r "$OUT/run" "$OUT/canfp"
# the CAN bus's record is checked like the rest: the first CAN frame's fingerprint
"$PY" -c "
import sys; p = sys.argv[1]; d = bytearray(open(p, 'rb').read())
assert d[28:28 + 15] == b'LINDY_CAN_FRAME'; d[28 + 15] ^= 0xff; open(p, 'wb').write(d)" "$OUT/canfp/run.lcmlog"
refused can-fingerprint "$OUT/canfp" "LINDY_CAN_FRAME does not decode"
cp -r "$OUT/run" "$OUT/junk"
"$PY" -c "
import sys; p = sys.argv[1]; d = bytearray(open(p, 'rb').read()); d[len(d) // 2:len(d) // 2] = b'junk'; open(p, 'wb').write(d)" "$OUT/junk/run.lcmlog"
refused garbage "$OUT/junk" "run.lcmlog: event"
# a sound log of a run that lost one cycle's telemetry (or one frame a cycle took): event 600's
# message left out, the events numbered again
drop() { # DIR CHANNEL
    "$PY" - "$1/run.lcmlog" "$2" <<'PYEOF'
import struct, sys
p, drop = sys.argv[1], sys.argv[2].encode()
d, out, at, n, skipped = open(p, "rb").read(), bytearray(), 0, 0, False
while at < len(d):
    sync, num, t, cl, dl = struct.unpack(">IqqII", d[at:at + 28])
    ch = d[at + 28:at + 28 + cl]
    body = d[at + 28:at + 28 + cl + dl]
    at += 28 + cl + dl
    if ch == drop and num > 600 and not skipped:
        skipped = True
        continue
    out += struct.pack(">IqqII", sync, n, t, cl, dl) + body
    n += 1
open(p, "wb").write(out)
PYEOF
}
cp -r "$OUT/run" "$OUT/lost-tel"; drop "$OUT/lost-tel" LINDY_CTL_TELEMETRY
refused lost-telemetry "$OUT/lost-tel" "telemetry of cycle [0-9]* is missing"
cp -r "$OUT/run" "$OUT/lost-frame"; drop "$OUT/lost-frame" LINDY_ROI_FRAME
refused lost-frame "$OUT/lost-frame" "does not hold"
refused set-controller "$OUT/run" "observer.KEY=VALUE" --set controller.omega_radps=3
refused set-bad-value "$OUT/run" "fusion" --set observer.fusion=bogus

echo "replay: $pass passed, $fail failed"
[ $fail -eq 0 ]
