#!/usr/bin/env bash
# The whole-system log of a lindy-run (README "Watching a run"): a lockstep run
# of the thesis circle over the loopback bus, then tests/tools/syslog_check.py
# on its directory:
#  - can.log is candump -L notation that python-can's log reader reads, frame
#    for frame what metrics.json counted and the plant says it sent and heard
#    (nothing lost), SYNCs on the 2 ms grid from the run's start, the PDO
#    pattern of 4 drives at 500 Hz (TPDO1 and RPDO1 each cycle, TPDO2 every
#    4th), each TPDO1 filed under the cycle whose encoder it carries;
#  - run.lcmlog, read with the LCM Python bindings, holds the ground truth,
#    telemetry, ROI requests, ROI frames and CAN channels, its CAN frames those
#    of can.log, every event's time the run's start plus the message's sim us;
#  - run.mcap, read with the mcap reader, has each channel with its schema
#    (the LCM types', foxglove.RawImage, foxglove.PoseInFrame) and as many
#    messages as the log, its images the log's frames;
#  - build/lib/lindy_lcmtypes.jar, lcm-spy's types, decodes every event of the
#    log with Debian's lcm.jar (tests/tools/SyslogJar.java);
# then: --no-plots says that run.mcap was not written, and --can-to-lcm puts
# every frame on the LCM URL, where a subscriber gets each; the converter alone
# gives the same counts, refuses a log with a broken fingerprint or cut short
# (exit 2, no output) and says when its types are missing (exit 3); lindy-replay still
# reads the log bit-exact.
set -u
RUN=build/bin/lindy-run
PY=build/venv/bin/python
TYPES=build/gen/python
OUT=$(mktemp -d /tmp/lindy-syslog-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
pass=0; fail=0
ok() { echo "ok   syslog $1"; pass=$((pass + 1)); }
ko() { echo "FAIL syslog $1"; fail=$((fail + 1)); }
finish() { echo "syslog: $pass passed, $fail failed"; [ $fail -eq 0 ]; exit $?; }

for f in "$RUN" build/bin/lindy-replay "$TYPES/lindy/__init__.py"; do
    [ -e "$f" ] || { ko "$f missing (make build)"; finish; }
done
if ! bash tools/vm/venv_setup.sh build/venv >"$OUT/venv.log" 2>&1; then
    ko "the venv with mcap, lcm and python-can could not be prepared"; sed 's/^/    /' "$OUT/venv.log" | tail -15; finish
fi

t0=$(date +%s%N)
if ! "$RUN" scenarios/circle-2mps.ini --lockstep --bus loopback --out "$OUT/run" --quiet >"$OUT/run.log" 2>&1; then
    ko "lindy-run exited non-zero"; sed 's/^/    /' "$OUT/run.log"; finish
fi
echo "    lindy-run with plots and run.mcap: $(( ($(date +%s%N) - t0) / 1000000 )) ms; $(grep 'CAN bus:' "$OUT/run.log" | sed 's/^ *//')"
ls -l "$OUT/run" | awk '/can.log|run.lcmlog|run.mcap/ {printf "    %-12s %10d bytes\n", $9, $5}'

"$PY" tests/tools/syslog_check.py "$OUT/run" "$TYPES" >"$OUT/check.log" 2>&1
while read -r line; do
    case "$line" in
    "ok   syslog "*) echo "$line"; pass=$((pass + 1)) ;;
    "FAIL syslog "*) echo "$line"; fail=$((fail + 1)) ;;
    esac
done <"$OUT/check.log"
grep -q '^syslog-check: ' "$OUT/check.log" || { ko "syslog_check.py did not finish"; sed 's/^/    /' "$OUT/check.log" | tail -20; }

# the jar of the LCM types that lcm-spy is given decodes every event of the log, as the Python types do
JAR=build/lib/lindy_lcmtypes.jar
pycounts=$("$PY" -c "
import collections, sys, lcm
c = collections.Counter(e.channel for e in lcm.EventLog(sys.argv[1], 'r'))
print('\n'.join('%s %d' % kv for kv in sorted(c.items())))" "$OUT/run/run.lcmlog")
if [ ! -s "$JAR" ] || [ ! -s /usr/share/java/lcm.jar ]; then
    ko "the types' jar: $JAR or /usr/share/java/lcm.jar (liblcm-java) missing"
elif jcounts=$(java -cp "/usr/share/java/lcm.jar:$JAR" tests/tools/SyslogJar.java "$OUT/run/run.lcmlog" 2>"$OUT/jar.log") &&
    [ -n "$pycounts" ] && [ "$jcounts" = "$pycounts" ]; then
    ok "the types' jar decodes every event (lcm-spy's types)"
else
    ko "the types' jar: Java counts '$jcounts' against Python's '$pycounts'"; sed 's/^/    /' "$OUT/jar.log"
fi

# A short run with --no-plots and --can-to-lcm on a URL of the test's own, an LCM subscriber
# (as lcm-spy would be) on it: no run.mcap and the summary says so; every frame recorded was
# published live, and the subscriber got each one.
sed 's/^duration_s = .*/duration_s = 0.2/' scenarios/circle-2mps.ini >"$OUT/short.ini"
URL="udpm://239.255.$((100 + $$ % 100)).$(($$ % 250 + 1)):$((20000 + $$ % 6000))?ttl=0"
"$PY" - "$URL" "$OUT/sub.ready" "$OUT/sub.stop" >"$OUT/sub.out" 2>&1 <<'PYEOF' &
import os, sys, time, lcm
lc = lcm.LCM(sys.argv[1])
n = [0]
lc.subscribe("LINDY_CAN_FRAME", lambda ch, data: n.__setitem__(0, n[0] + 1)).set_queue_capacity(100000)
open(sys.argv[2], "w").close()
end = time.time() + 60
while time.time() < end and not os.path.exists(sys.argv[3]):
    lc.handle_timeout(50)
for _ in range(10):  # what is still queued
    lc.handle_timeout(10)
print(n[0])
PYEOF
sub=$!
for _ in $(seq 100); do [ -e "$OUT/sub.ready" ] && break; sleep 0.1; done
"$RUN" "$OUT/short.ini" --lockstep --bus loopback --lcm-url "$URL" --can-to-lcm --out "$OUT/noplots" --quiet --no-plots \
    >"$OUT/noplots.log" 2>&1; rc=$?
touch "$OUT/sub.stop"; wait $sub
if [ $rc -eq 0 ] && grep -q 'run.mcap not written: --no-plots' "$OUT/noplots.log" && [ ! -e "$OUT/noplots/run.mcap" ] &&
    [ -s "$OUT/noplots/can.log" ] && grep -q '"mcap": "skipped"' "$OUT/noplots/metrics.json"; then
    ok "--no-plots says run.mcap was not written"
else
    ko "--no-plots: rc $rc, no line saying run.mcap was not written, or a run.mcap, or no can.log"; sed 's/^/    /' "$OUT/noplots.log"
fi
if "$PY" - "$OUT/noplots/metrics.json" "$(cat "$OUT/sub.out")" <<'PYEOF'
import json, sys
c = json.load(open(sys.argv[1]))["log"]["can"]
got = int(sys.argv[2]) if sys.argv[2].isdigit() else -1
print("    --can-to-lcm: %d frames recorded, %d published, %d received by the subscriber" % (c["frames"], c["published"], got))
sys.exit(0 if c["frames"] > 1000 and c["published"] == c["frames"] == got and c["publish_errors"] == 0 else 1)
PYEOF
then ok "--can-to-lcm: every frame live on the LCM URL"
else ko "--can-to-lcm: $(cat "$OUT/sub.out" | tail -3)"; fi

# the converter alone on the run's log: the same channels and counts as lindy-run's run.mcap
counts() { # MCAP -> "topic count" lines
    "$PY" -c "
import sys
from mcap.reader import make_reader
s = make_reader(open(sys.argv[1], 'rb')).get_summary()
for cid, ch in sorted(s.channels.items(), key=lambda c: c[1].topic):
    print(ch.topic, s.schemas[ch.schema_id].name, s.statistics.channel_message_counts.get(cid, 0))" "$1"
}
if "$PY" tools/lcmlog_to_mcap.py "$OUT/run/run.lcmlog" -o "$OUT/alone.mcap" --quiet >"$OUT/alone.log" 2>&1 &&
    [ -n "$(counts "$OUT/alone.mcap")" ] && [ "$(counts "$OUT/alone.mcap")" = "$(counts "$OUT/run/run.mcap")" ]; then
    ok "lcmlog_to_mcap.py alone: the same channels and counts"
else
    ko "lcmlog_to_mcap.py alone"; sed 's/^/    /' "$OUT/alone.log"
fi
# a broken fingerprint in the first LINDY_CAN_FRAME event: exit 2 naming it, no output left
"$PY" - "$OUT/run/run.lcmlog" "$OUT/broken.lcmlog" <<'PYEOF'
import struct, sys
d = bytearray(open(sys.argv[1], "rb").read())
at = 0
while at < len(d):
    _, num, _, cl, dl = struct.unpack(">IqqII", d[at:at + 28])
    if d[at + 28:at + 28 + cl] == b"LINDY_CAN_FRAME":
        d[at + 28 + cl] ^= 0xff
        break
    at += 28 + cl + dl
open(sys.argv[2], "wb").write(d)
PYEOF
"$PY" tools/lcmlog_to_mcap.py "$OUT/broken.lcmlog" -o "$OUT/broken.mcap" >"$OUT/broken.log" 2>&1; rc=$?
if [ $rc -eq 2 ] && grep -q 'LINDY_CAN_FRAME.*does not decode' "$OUT/broken.log" && [ ! -e "$OUT/broken.mcap" ] && [ ! -e "$OUT/broken.mcap.part" ]; then
    ok "lcmlog_to_mcap.py refuses a broken fingerprint"
else
    ko "lcmlog_to_mcap.py on a broken fingerprint: rc $rc"; sed 's/^/    /' "$OUT/broken.log"
fi
head -c -100 "$OUT/run/run.lcmlog" >"$OUT/cut.lcmlog"
"$PY" tools/lcmlog_to_mcap.py "$OUT/cut.lcmlog" -o "$OUT/cut.mcap" >"$OUT/cut.log" 2>&1; rc=$?
if [ $rc -eq 2 ] && grep -q 'cut short' "$OUT/cut.log" && [ ! -e "$OUT/cut.mcap" ]; then ok "lcmlog_to_mcap.py refuses a log cut short"
else ko "lcmlog_to_mcap.py on a log cut short: rc $rc"; sed 's/^/    /' "$OUT/cut.log"; fi
"$PY" tools/lcmlog_to_mcap.py "$OUT/run/run.lcmlog" -o "$OUT/notypes.mcap" --types "$OUT/none" >"$OUT/notypes.log" 2>&1; rc=$?
if [ $rc -eq 3 ] && grep -q 'no Python LCM types' "$OUT/notypes.log"; then ok "lcmlog_to_mcap.py says the types are missing"
else ko "lcmlog_to_mcap.py without types: rc $rc"; sed 's/^/    /' "$OUT/notypes.log"; fi

# lindy-replay reads the log with its CAN channel, bit for bit
if build/bin/lindy-replay "$OUT/run" --out "$OUT/replay" >"$OUT/replay.log" 2>&1 &&
    "$PY" -c 'import json, sys; r = json.load(open(sys.argv[1]))["replay"]; sys.exit(0 if r["bit_exact"] and r["compared"] > 500 else 1)' "$OUT/replay/metrics.json"; then
    ok "lindy-replay reads the log bit-exact"
else
    ko "lindy-replay on the log"; sed 's/^/    /' "$OUT/replay.log"
fi
finish
