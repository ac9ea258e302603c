#!/usr/bin/env bash
# Runs every test program given on the command line, prints each program's
# verdict and a closing "N passed, N failed" line counting cmocka test cases.
# Exit status is non-zero when any test case or program failed.
set -u
pass=0; fail=0; skipped=0; bad_progs=()
logdir=build/test-logs; mkdir -p "$logdir"
for t in "$@"; do
  name=${t#build/test/}; log="$logdir/${name//\//_}.log"
  start=$(date +%s.%N)
  timeout 600 "$t" >"$log" 2>&1; rc=$?
  secs=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}')
  p=$(sed -n 's/^\[  PASSED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END{print s+0}')
  f=$(sed -n 's/^\[  FAILED  \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END{print s+0}')
  k=$(sed -n 's/^\[  SKIPPED \] \([0-9]*\) test.*/\1/p' "$log" | awk '{s+=$1} END{print s+0}')
  skipped=$((skipped + k))
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi   # crash or sanitizer abort
  if [ "$p" -eq 0 ] && [ "$f" -eq 0 ]; then f=1; fi    # ran no test case: that is a failure
  pass=$((pass + p)); fail=$((fail + f))
  if [ "$rc" -eq 0 ] && [ "$f" -eq 0 ]; then
    printf 'ok    %-40s %4d cases  %5ss\n' "$name" "$p" "$secs"
  else
    printf 'FAIL  %-40s rc=%d, %d failed  (log: %s)\n' "$name" "$rc" "$f" "$log"
    grep -E '^\[  (FAILED|ERROR)|ERROR|runtime error|AddressSanitizer|error:' "$log" | head -20 | sed 's/^/      /'
    bad_progs+=("$name")
  fi
done
echo "tests: $pass passed, $fail failed, $skipped skipped"
[ "$fail" -eq 0 ] && [ "${#bad_progs[@]}" -eq 0 ]
