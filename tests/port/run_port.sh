#!/bin/bash
# Golden-vector runs of the port images under QEMU (semihosting; the exit
# status is the number of failed cases), with the TCG instruction-count plugin
# on the full-cycle window. With --report, also writes PB/port.json and prints
# the footprint / stack / instruction table (tests/port/port_report.py).
#   run_port.sh BUILD/port [--report]
set -u
PB=$1
REPORT=${2:-}
VARIANTS="ref eigen"
passed=0
failed=0
for tb in "m7 mps2-an500" "m4 mps2-an386"; do
    set -- $tb
    t=$1 board=$2
    for v in $VARIANTS; do
        elf=$PB/$t/$v/test.elf
        start=0x$(arm-none-eabi-nm "$elf" | awk '$3=="port_icount_start"{print $1}')
        stop=0x$(arm-none-eabi-nm "$elf" | awk '$3=="port_icount_stop"{print $1}')
        log=$PB/$t/$v/test.log
        timeout 300 qemu-system-arm -M "$board" -nographic -semihosting-config enable=on,target=native \
            -kernel "$elf" -plugin "$PB/libicount.so,start=$start,stop=$stop,out=$PB/$t/$v/icount.txt" >"$log" 2>&1
        rc=$?
        sed 's/^/  /' "$log"
        if [ $rc -eq 0 ] && grep -q '^port: [0-9]* passed, 0 failed' "$log"; then
            echo "port-run: $t/$v ok"
            passed=$((passed + 1))
        else
            echo "port-run: $t/$v FAILED (exit $rc)"
            failed=$((failed + 1))
        fi
    done
done
if [ "$REPORT" = "--report" ]; then
    /usr/bin/python3 tests/port/port_report.py "$PB" || failed=$((failed + 1))
fi
echo "port: $passed passed, $failed failed"
[ $failed -eq 0 ]
