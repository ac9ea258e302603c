#!/usr/bin/env bash
# Compares the results the reference and the Eigen backends printed in the
# same tests (lines "LA_RESULT name v1 v2 ..." and "IDM_RESULT ..." as hex
# floats in build/test-logs): relative difference <= 1e-12 per vector.
set -euo pipefail
logs=build/test-logs
for t in test_la test_idm; do
  for f in "$logs/rel_ref_$t.log" "$logs/rel_eigen_$t.log"; do
    [ -s "$f" ] || { echo "compare_backends: missing $f (run the tests first)" >&2; exit 2; }
  done
done
python3 - "$logs" <<'PY'
import math, sys
logs = sys.argv[1]
def load(path):
    out = {}
    for line in open(path):
        p = line.split()
        if p and p[0] in ("LA_RESULT", "IDM_RESULT"):
            out[p[1]] = [float.fromhex(v) for v in p[2:]]
    return out
worst, n, bad = 0.0, 0, []
for t in ("test_la", "test_idm"):
    a, b = load(f"{logs}/rel_ref_{t}.log"), load(f"{logs}/rel_eigen_{t}.log")
    if not a or set(a) != set(b):
        print(f"compare_backends: {t}: result sets differ or are empty", file=sys.stderr); sys.exit(1)
    for k in sorted(a):
        x, y = a[k], b[k]
        d = math.sqrt(sum((p - q) ** 2 for p, q in zip(x, y))) / max(math.sqrt(sum(q * q for q in y)), 1e-300)
        n += 1; worst = max(worst, d)
        if len(x) != len(y) or d > 1e-12: bad.append((k, d))
for k, d in bad: print(f"compare_backends: {k}: ref vs eigen relative difference {d:.3g} > 1e-12")
print(f"backends: {n} result vectors compared, max relative difference ref vs eigen {worst:.3g}")
sys.exit(1 if bad else 0)
PY
