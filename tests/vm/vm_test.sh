#!/bin/bash
# The VM part of `make test` (and all of `make test-vm`): boots the SocketCAN
# VM once and runs tests/vm/guest_tests.sh in it, tests (a)-(d).
#
# LINDY_SKIP_VM=1 is the only way to skip it, and says so. Anything else that
# keeps the VM from running (no qemu, no kernel, qemu failing, the 5-minute
# budget exceeded) is a failure with its reason.
set -u
cd "$(dirname "$0")/../.." || exit 1
if [ "${LINDY_SKIP_VM:-0}" = 1 ]; then
    echo "vm: SKIPPED because LINDY_SKIP_VM=1: the SocketCAN VM tests (a)-(d) did not run"
    echo "vm: 0 passed, 0 failed, 4 skipped"
    exit 0
fi
BUDGET_S=${LINDY_VM_BUDGET_S:-300}
OUT=build/vm/out/test
fail_all() {
    echo "vm: FAIL: $*"
    echo "vm: 0 passed, 1 failed"
    exit 1
}
t0=$(date +%s.%N)
bash tools/vm/vm_setup.sh build/vm >build/vm-setup.log 2>&1 || { cat build/vm-setup.log; fail_all "the VM could not be prepared"; }
bash tools/vm/venv_setup.sh build/venv || fail_all "the venv with python-canopen could not be prepared"
for f in build/bin/lindy-run build/bin/lindy-plant build/test/{rel,asan}/hal/{test_can,test_can_loopback,test_can_socketcan}; do
    [ -x "$f" ] || fail_all "$f missing: run make build first"
done
command -v candump >/dev/null || fail_all "candump not found (Debian package can-utils; make deps installs it)"
rm -rf "$OUT"
mkdir -p "$OUT" || fail_all "cannot create $OUT"

t1=$(date +%s.%N)
echo "vm: booting the SocketCAN VM (kernel $(cat build/vm/kernel-version), TCG), budget ${BUDGET_S} s"
bash tools/vm/run_vm.sh -o "$OUT" -t "$BUDGET_S" bash tests/vm/guest_tests.sh "$OUT" 2>&1 | tee "$OUT/console.log"
rc=${PIPESTATUS[0]}
t2=$(date +%s.%N)
vm_s=$(awk -v a="$t1" -v b="$t2" 'BEGIN{printf "%.1f", b-a}')
boot=$(sed -n 's/^\[vm \([0-9.]*\)\] boot done.*/\1/p' "$OUT/console.log" | head -1)

pass=0
failn=0
if [ -s "$OUT/results.txt" ]; then
    pass=$(grep -c '^PASS' "$OUT/results.txt")
    failn=$(grep -c '^FAIL' "$OUT/results.txt")
fi
for t in a_socketcan_transport b_hil_vcan0 c_candump_decode d_python_canopen; do
    line=$(grep " $t " "$OUT/results.txt" 2>/dev/null | head -1)
    if [ -n "$line" ]; then
        printf 'vm: %-4s %-22s %6ss  %s\n' $(echo "$line" | cut -d' ' -f1-3) "$(echo "$line" | cut -d' ' -f4-)"
    else
        echo "vm: FAIL $t: did not run (VM exit status $rc)"
        failn=$((failn + 1))
    fi
done
case $rc in
    0 | 1) ;;
    124) echo "vm: FAIL: the VM part exceeded its budget of ${BUDGET_S} s" ;;
    *) echo "vm: FAIL: the VM ended with status $rc (see $OUT/console.log)" ;;
esac
[ $rc -ne 0 ] && [ "$failn" -eq 0 ] && failn=1
echo "vm: guest kernel boot to init ${boot:-?} s; VM part ${vm_s} s (qemu start to exit), with setup $(awk -v a="$t0" -v b="$t2" 'BEGIN{printf "%.1f", b-a}') s"
echo "vm: $pass passed, $failn failed"
[ "$failn" -eq 0 ]
