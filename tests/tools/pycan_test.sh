#!/usr/bin/env bash
# python-can's interface "lindy" (python/lindy_can) on the loopback CAN bus:
#   (1) its unit tests (python/lindy_can/tests): the datagram codec, checked
#       against the C decoder too, the bus spec, bad datagrams counted;
#   (2) tests/tools/pycan_test.py: lindy-candump and Python on one bus both
#       ways, python-canopen against lindy-plant's four drives (SDO identity,
#       parameters and aborts, NMT and heartbeats) and `python -m can.logger`.
# The venv is build/venv with python-canopen, python-can and lindy_can
# (tools/vm/venv_setup.sh, cached). Bus and LCM ports are private to the run.
# The VM test keeps the SocketCAN path (tests/vm/vm_test.sh).
# Usage: bash tests/tools/pycan_test.sh   (from the repository root, after make build)
set -u
PY=build/venv/bin/python
PORT=$((20000 + $$ % 30000))
BUS="loopback:239.255.76.69:${PORT}"
LCM_URL="udpm://239.255.76.67:${PORT}?ttl=0"
OUT=$(mktemp -d /tmp/lindy-pycan-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
pass=0
fail=0

for b in build/bin/lindy-plant build/bin/lindy-candump build/bin/lindy-cansend; do
    [ -x "$b" ] || { echo "pycan: $b missing (run make build)"; echo "pycan: 0 passed, 1 failed"; exit 1; }
done
if ! bash tools/vm/venv_setup.sh build/venv >"$OUT/venv.log" 2>&1; then
    echo "FAIL  the venv with python-canopen and lindy_can could not be prepared"
    sed 's/^/      /' "$OUT/venv.log" | tail -15
    echo "pycan: 0 passed, 1 failed"
    exit 1
fi

# (1) unit tests: one line per test from unittest -v
timeout 120 "$PY" -m unittest discover -s python/lindy_can/tests -v >"$OUT/unit.log" 2>&1
unit_rc=$?
while read -r line; do
    case "$line" in
    *" ... ok") echo "ok    unit ${line% ... ok}"; pass=$((pass + 1)) ;;
    *" ... FAIL" | *" ... ERROR") echo "FAIL  unit $line"; fail=$((fail + 1)) ;;
    esac
done <"$OUT/unit.log"
if [ "$unit_rc" -ne 0 ] || [ "$pass" -eq 0 ]; then
    fail=$((fail + 1))
    echo "FAIL  unit tests exited $unit_rc after $pass passed"
    grep -v ' \.\.\. ok$' "$OUT/unit.log" | sed 's/^/      /' | tail -30
fi

# (2) against the C side and the drives
timeout 180 "$PY" tests/tools/pycan_test.py --bus "$BUS" --lcm-url "$LCM_URL" --plant build/bin/lindy-plant \
    --candump build/bin/lindy-candump --cansend build/bin/lindy-cansend --eds hal/canopen/lindy_drive.eds --out "$OUT/plant" >"$OUT/plant.log" 2>&1
plant_rc=$?
grep -E '^(ok |FAIL )' "$OUT/plant.log"
p=$(sed -n 's/^pycan-plant: \([0-9]*\) passed, \([0-9]*\) failed$/\1 \2/p' "$OUT/plant.log")
if [ -n "$p" ]; then
    pass=$((pass + ${p% *}))
    fail=$((fail + ${p#* }))
fi
if [ "$plant_rc" -ne 0 ] && { [ -z "$p" ] || [ "${p#* }" = 0 ]; }; then
    fail=$((fail + 1))
    echo "FAIL  pycan_test.py exited $plant_rc"
    grep -vE '^(ok |FAIL )' "$OUT/plant.log" | sed 's/^/      /' | tail -20
    [ -f "$OUT/plant/plant.log" ] && sed 's/^/      plant: /' "$OUT/plant/plant.log" | tail -10
fi

echo "pycan: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
