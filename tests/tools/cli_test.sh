#!/usr/bin/env bash
# The command line every binary shares (README "Versions and exit codes"), for each
# executable in build/bin (the twelve below must be there; any other is checked too):
#  - --help exits 0 with the usage on stdout, nothing on stderr, and the exit codes
#    ("Exit status: ... 1 bad ...");
#  - --version exits 0 with one line "NAME VERSION (git GITID)" on stdout, VERSION the
#    tree's and GITID the build's (build/gen/version/lindy_version.h);
#  - an unknown option exits 1, the usage code every --help documents, naming the option
#    on stderr and printing nothing on stdout;
#  - the README's exit-code table has a row for it.
# lindy-candump -s LEVEL (silent) and -T, lindy-cansend: one frame sent and counted silently.
# lindy-run: --bus loopback:GROUP:PORT and --lcm-url URL: a short lockstep run of the thesis
# circle on both succeeds, its summary's first line names them, and lindy-ctl's record
# says it ran on that bus; a bad URL and bad loopback specs are refused with exit 1 and
# the reason, before any output is written.
# --set SECTION.KEY=VALUE: lindy-run's processes read the changed text (the plant's dt and the
# controller's name show it); lindy-run, lindy-ctl, lindy-plant, lindy-observe and
# lindy-calibrate refuse a bad one with exit 1 and the reason.
set -u
BIN=build/bin
OUT=$(mktemp -d /tmp/lindy-cli-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
fail=0; pass=0
ok() { echo "ok   cli $1"; pass=$((pass + 1)); }
ko() { echo "FAIL cli $1"; fail=$((fail + 1)); }

EXPECTED="lindy-calibrate lindy-camera-shot lindy-candump lindy-cansend lindy-cia402-master lindy-ctl lindy-idm-check lindy-model-demo
          lindy-observe lindy-plant lindy-replay lindy-run lindy-stub-ctl lindy-video"
VERSION=$(cat VERSION)
GIT_ID=$(sed -n 's/^#define LINDY_GIT_ID "\(.*\)"$/\1/p' build/gen/version/lindy_version.h 2>/dev/null)
[ -n "$GIT_ID" ] || { ko "no git id in build/gen/version/lindy_version.h (make build first)"; GIT_ID='?'; }
# the README's table: from its heading to the next heading
TABLE=$(sed -n '/^## Versions and exit codes/,/^## /p' README.md)

for name in $EXPECTED; do
    [ -x "$BIN/$name" ] || ko "$name: not built in $BIN"
done

bins=()
for p in "$BIN"/*; do
    [ -f "$p" ] && [ -x "$p" ] && bins+=("$p")
done
for path in "${bins[@]}"; do
    name=$(basename "$path")

    "$path" --help >"$OUT/help.out" 2>"$OUT/help.err" </dev/null; rc=$?
    if [ $rc -ne 0 ]; then ko "$name --help: exit $rc"
    elif ! grep -qi 'usage' "$OUT/help.out"; then ko "$name --help: no usage on stdout"
    elif [ -s "$OUT/help.err" ]; then ko "$name --help: writes to stderr: $(head -1 "$OUT/help.err")"
    elif ! tr '\n' ' ' <"$OUT/help.out" | grep -Eq 'Exit status: 0 [^.]*1 bad'; then
        ko "$name --help: the exit codes are not documented (Exit status: 0 ..., 1 bad ...)"
    else ok "$name --help"; fi

    "$path" --version >"$OUT/ver.out" 2>"$OUT/ver.err" </dev/null; rc=$?
    want="$name $VERSION (git $GIT_ID)"
    if [ $rc -ne 0 ]; then ko "$name --version: exit $rc"
    elif [ "$(cat "$OUT/ver.out")" != "$want" ]; then ko "$name --version: '$(head -c 200 "$OUT/ver.out")', expected '$want'"
    elif [ -s "$OUT/ver.err" ]; then ko "$name --version: writes to stderr: $(head -1 "$OUT/ver.err")"
    else ok "$name --version: $want"; fi

    "$path" --no-such-option >"$OUT/bad.out" 2>"$OUT/bad.err" </dev/null; rc=$?
    if [ $rc -ne 1 ]; then ko "$name --no-such-option: exit $rc, the usage code is 1"
    elif ! grep -q -- "--no-such-option" "$OUT/bad.err"; then ko "$name --no-such-option: stderr does not name it"
    elif [ -s "$OUT/bad.out" ]; then ko "$name --no-such-option: writes to stdout"
    else ok "$name --no-such-option: exit 1, $(head -1 "$OUT/bad.err" | sed "s|^$BIN/||")"; fi

    if grep -q "^| \`$name\` | " <<<"$TABLE"; then ok "$name in the README's exit-code table"
    else ko "$name: no row in the README's table (## Versions and exit codes)"; fi
done

#---------------------------------------------------------------- lindy-run --bus, --lcm-url
RUN=$BIN/lindy-run
# The given group and a port of this test's own: two trees testing at once do not share a bus.
BUS="loopback:239.255.1.2:$((23456 + $$ % 2000))"
URL="udpm://239.255.1.3:$((21456 + $$ % 2000))?ttl=0"
sed 's/^duration_s = .*/duration_s = 0.3/' scenarios/circle-2mps.ini >"$OUT/short.ini"
"$RUN" "$OUT/short.ini" --lockstep --bus "$BUS" --lcm-url "$URL" --out "$OUT/run" --quiet --no-plots \
    >"$OUT/run.out" 2>"$OUT/run.err"; rc=$?
first=$(head -1 "$OUT/run.out")
if [ $rc -ne 0 ]; then ko "lindy-run --bus $BUS --lcm-url $URL: exit $rc"; sed 's/^/    /' "$OUT/run.err" | tail -5
elif [[ "$first" != "lindy-run short (lockstep, bus $BUS, lcm $URL, seed 1): "* ]]; then
    ko "lindy-run: the summary's first line names neither bus nor URL: $first"
else ok "lindy-run --bus $BUS --lcm-url $URL: exit 0; $first"; fi
if grep -q "\"bus\": \"$BUS\"" "$OUT/run/metrics.json" 2>/dev/null; then ok "lindy-run: lindy-ctl's record names $BUS"
else ko "lindy-run: metrics.json's bus (from lindy-ctl's record) is not $BUS"; fi

# The private URL when none is given, named all the same.
"$RUN" "$OUT/short.ini" --lockstep --bus "$BUS" --out "$OUT/run2" --quiet --no-plots >"$OUT/run2.out" 2>&1; rc=$?
first=$(head -1 "$OUT/run2.out")
if [ $rc -eq 0 ] && [[ "$first" == *", bus $BUS, lcm udpm://239.255."*"?ttl=0, seed 1): "* ]]; then
    ok "lindy-run without --lcm-url: its own URL named: $first"
else ko "lindy-run without --lcm-url: exit $rc, $first"; fi

# refused NAME MESSAGE-PATTERN args...: exit 1, the pattern on stderr, no output directory
refused() {
    local name=$1 pat=$2; shift 2
    local msg rc
    msg=$("$RUN" "$OUT/short.ini" --out "$OUT/x-$name" --quiet --no-plots "$@" 2>&1 >/dev/null); rc=$?
    if [ $rc -eq 1 ] && grep -q -- "$pat" <<<"$msg" && [ ! -e "$OUT/x-$name" ]; then ok "lindy-run refuses $name: $(tail -1 <<<"$msg")"
    else ko "lindy-run refuses $name: rc $rc, $([ -e "$OUT/x-$name" ] && echo 'output written, ')message: $msg"; fi
}
refused "an unknown provider" "--lcm-url 'bogus://x': expected udpm://" --lcm-url bogus://x
refused "an in-process URL" "--lcm-url 'memq://': expected udpm://" --lcm-url memq://
refused "a bad group" "--lcm-url 'udpm://notagroup:7667': lcm: lcm_create failed" --lcm-url udpm://notagroup:7667
refused "a long URL" "--lcm-url: longer than" --lcm-url "udpm://239.255.1.3:7667?ttl=0&$(printf 'x%.0s' {1..200})"
refused "a loopback port 0" "--bus 'loopback:239.255.1.2:0': .*port must be 1..65535" --bus loopback:239.255.1.2:0
refused "a loopback unicast group" "not an IPv4 multicast group" --bus loopback:10.1.2.3:23456
refused "an unknown bus" "--bus 'loopbackx': expected auto" --bus loopbackx

#---------------------------------------------------------------- --set SECTION.KEY=VALUE
# lindy-run hands the changed text to both processes: the plant steps at the dt it was given and
# the controller runs under the name it was given (ctl.log), and DIR/scenario.ini holds both keys
"$RUN" "$OUT/short.ini" --lockstep --bus "$BUS" --out "$OUT/set" --quiet --no-plots --set plant.dt_s=0.0005 \
    --set scenario.name=set-by-cli >"$OUT/set.out" 2>&1; rc=$?
if [ $rc -eq 0 ] && grep -q 'dt 0.0005 s' "$OUT/set/plant.log" && grep -q '^lindy-ctl: set-by-cli;' "$OUT/set/ctl.log" &&
    grep -q '^dt_s = 0.0005$' "$OUT/set/scenario.ini" && grep -q '^name = set-by-cli$' "$OUT/set/scenario.ini" &&
    ! grep -q 'set-by-cli' "$OUT/short.ini"; then
    ok "lindy-run --set: the plant and lindy-ctl read DIR/scenario.ini with both keys changed"
else ko "lindy-run --set: exit $rc; plant: $(grep -o 'dt [0-9.]* s' "$OUT/set/plant.log" 2>/dev/null), ctl: $(head -1 "$OUT/set/ctl.log" 2>/dev/null)"; fi
# every tool that reads a scenario refuses a bad --set with exit 1 and the reason
setrefused() {
    local what=$1 pat=$2; shift 2
    local msg rc
    msg=$("$@" 2>&1 >/dev/null); rc=$?
    if [ $rc -eq 1 ] && grep -q -- "$pat" <<<"$msg"; then ok "$what: exit 1, $(head -1 <<<"$msg" | cut -c1-140)"
    else ko "$what: rc $rc, message: $(head -3 <<<"$msg")"; fi
}
setrefused "lindy-run --set out of range" "(with --set):.*\[noise\] image_px = '-1'" \
    "$RUN" "$OUT/short.ini" --lockstep --set noise.image_px=-1 --out "$OUT/x-run"
setrefused "lindy-ctl --set out of range" "(with --set):.*\[controller\] zeta = '-1'" \
    "$BIN/lindy-ctl" "$OUT/short.ini" --lockstep --set controller.zeta=-1
for tool in lindy-run lindy-ctl; do
    setrefused "$tool --set without a key" "expected SECTION.KEY=VALUE" "$BIN/$tool" "$OUT/short.ini" --lockstep --set noise=1
done
setrefused "lindy-plant --set unknown key" "(with --set):.*\[noise\] bogus: unknown key" "$BIN/lindy-plant" --config "$OUT/short.ini" \
    --set noise.bogus=1
setrefused "lindy-observe --set out of range" "\[observer\] window" "$BIN/lindy-observe" scenarios/observe-halfcircle.ini \
    --out "$OUT/obs" --set observer.window=0
setrefused "lindy-calibrate --set out of range" "\[calibration\] poses = 2" "$BIN/lindy-calibrate" scenarios/calibrate-short.ini \
    --out "$OUT/cal" --set calibration.poses=2

#---------------------------------------------------------------- can-utils' meanings
# lindy-candump -s is candump's silent level, -T its timeout; sending is lindy-cansend's: a frame sent
# on a private loopback group is counted by a silent dump, which prints nothing and ends on -T
CBUS="loopback:239.255.1.4:$((25456 + $$ % 2000))"
timeout 10 "$BIN/lindy-candump" -s 2 -v -T 1500 "$CBUS" >"$OUT/dump.out" 2>"$OUT/dump.err" &
dpid=$!
for _ in $(seq 50); do grep -q "lindy-candump: " "$OUT/dump.err" 2>/dev/null && break; sleep 0.05; done
"$BIN/lindy-cansend" "$CBUS" 123#DEADBEEF; src=$?
wait $dpid; drc=$?
if [ $src -eq 0 ] && [ $drc -eq 0 ] && [ ! -s "$OUT/dump.out" ] && grep -q '^lindy-candump: 1 frames$' "$OUT/dump.err"; then
    ok "lindy-cansend sends, lindy-candump -s 2 counts it silently and ends on -T"
else ko "cansend rc $src, candump rc $drc, stdout $(wc -c <"$OUT/dump.out") bytes, stderr: $(tr '\n' ' ' <"$OUT/dump.err")"; fi
setrefused "lindy-candump -s with a frame" "to send a frame: lindy-cansend BUS ID#DATA" "$BIN/lindy-candump" -s 123#00 "$CBUS"
setrefused "lindy-cansend a bad frame" "'123#XYZ'" "$BIN/lindy-cansend" "$CBUS" 123#XYZ

#---------------------------------------------------------------- lindy-idm-check, every plant
# The exact IDM check of each plant on the thesis circle (the Delta's tool turning; the 3-RRR's circle within its
# workspace, three passes in xy, its platform turning, tools/lindy_idm_check.c): NRMSE per motor within 0.5 %, loops
# closed within 10 um (measured: Quattro 0.17 %, 1.7 um; Delta 0.10 %, 6.5 um; 3-RRR 0.10 %, 1.9 um, 515 samples;
# Orthoglide, the thesis circle as it is, 0.051 %, 1.8 um; five-bar, three passes of the xy circle, 0.058 %, 3.6 um;
# Gough-Stewart, a 0.1 m horizontal circle at 1 m/s, its platform turning 0.1 rad about x, y, z, 0.11 %, 2.4 um).
for spec in quattro:4:700 delta:4:700 three_rrr:3:500 orthoglide:3:700 five_bar:2:700 gough_stewart:6:700; do
    robot=${spec%%:*}; nmot=${spec#*:}; nmot=${nmot%%:*}; nmin=${spec##*:}
    "$BIN/lindy-idm-check" --robot $robot --traj circle --json >"$OUT/idm-$robot.json" 2>"$OUT/idm-$robot.err"; rc=$?
    verdict=$(/usr/bin/python3 - "$OUT/idm-$robot.json" $nmot $nmin <<'PY' 2>&1
import json, sys
r = json.load(open(sys.argv[1]))
nmot, nmin = int(sys.argv[2]), int(sys.argv[3])
bad = [f"motor {i + 1} NRMSE {v:.4%}" for i, v in enumerate(r["nrmse"]) if not v <= 0.005]
if len(r["nrmse"]) != nmot: bad.append(f'{len(r["nrmse"])} motors')
if not r["loop_violation_max_m"] <= 10e-6: bad.append(f'loop violation {r["loop_violation_max_m"]:.3g} m')
if not r["samples"] > nmin: bad.append(f'{r["samples"]} samples')
print("; ".join(bad) if bad else f'NRMSE max {r["nrmse_max"]:.4%}, loop violation {r["loop_violation_max_m"]:.3g} m')
sys.exit(1 if bad else 0)
PY
    ); prc=$?
    if [ $rc -ne 0 ]; then ko "lindy-idm-check --robot $robot: exit $rc: $(head -1 "$OUT/idm-$robot.err")"
    elif [ $prc -ne 0 ]; then ko "lindy-idm-check --robot $robot --traj circle: $verdict"
    else ok "lindy-idm-check --robot $robot --traj circle: $verdict"; fi
done
if "$BIN/lindy-idm-check" --help | grep -q -- "--robot quattro|delta|three_rrr|orthoglide|five_bar|gough_stewart"; then
    ok "lindy-idm-check --help lists quattro, delta, three_rrr, orthoglide, five_bar, gough_stewart"
else ko "lindy-idm-check --help does not list quattro|delta|three_rrr|orthoglide|five_bar|gough_stewart"; fi
setrefused "lindy-idm-check --robot gough_stewart --traj square" "plays the circle only" \
    "$BIN/lindy-idm-check" --robot gough_stewart --traj square

echo "cli: $pass passed, $fail failed"
[ $fail -eq 0 ]
