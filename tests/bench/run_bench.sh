#!/usr/bin/env bash
# Runs benchmark programs and collects their results.
#
#   tests/bench/run_bench.sh OUTDIR BIN [BIN ...]
#
# Each BIN prints one JSON object per line on stdout. The lines of all of them
# go into OUTDIR/bench.json as {"machine": "...", "results": [...]}, with the
# machine described on one line (CPU, cores, kernel, compiler, date). A table
# follows on stdout: per benchmark name the p50/p99 of every backend and the
# eigen/ref ratio of the p50. Exits non-zero if a program fails, prints
# nothing, or prints a line that is not a JSON object.
set -euo pipefail

if [ "$#" -lt 2 ]; then
  echo "usage: $0 OUTDIR BIN [BIN ...]" >&2
  exit 2
fi
outdir=$1; shift
mkdir -p "$outdir"
command -v python3 >/dev/null || { echo "run_bench: python3 not found" >&2; exit 2; }

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -1)
compiler=$(${CC:-gcc} --version 2>/dev/null | head -1 || echo "unknown compiler")
machine="${cpu:-unknown CPU}; $(nproc) cpus; $(uname -sr); ${compiler}; $(date -u +%Y-%m-%dT%H:%M:%SZ)"

i=0
for bin in "$@"; do
  i=$((i + 1))
  if [ ! -x "$bin" ]; then echo "run_bench: not an executable: $bin" >&2; exit 1; fi
  echo "run_bench: $bin" >&2
  rc=0; "$bin" >"$tmp/$i.jsonl" 2>"$tmp/$i.err" || rc=$?
  if [ "$rc" -ne 0 ]; then
    echo "run_bench: $bin failed (exit $rc)" >&2
    sed 's/^/  /' "$tmp/$i.err" >&2
    exit 1
  fi
  printf '%s\n' "$bin" >"$tmp/$i.name"
done

python3 - "$outdir/bench.json" "$machine" "$tmp" "$i" <<'PY'
import json, os, sys

out, machine, tmp, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
results = []
for k in range(1, n + 1):
    name = open(os.path.join(tmp, f"{k}.name")).read().strip()
    lines = [l for l in open(os.path.join(tmp, f"{k}.jsonl")) if l.strip()]
    if not lines:
        sys.exit(f"run_bench: {name} printed no results")
    for l in lines:
        try:
            r = json.loads(l)
        except json.JSONDecodeError as e:
            sys.exit(f"run_bench: {name}: not JSON ({e}): {l.strip()}")
        timed = isinstance(r, dict) and {"name", "backend", "ns_p50", "ns_p99", "calls"} <= r.keys()
        valued = isinstance(r, dict) and {"name", "backend", "value"} <= r.keys()
        if not (timed or valued):
            sys.exit(f"run_bench: {name}: result needs name/backend and ns_p50/ns_p99/calls or value: {l.strip()}")
        results.append(r)

with open(out + ".tmp", "w") as f:
    # one result per line, so that two runs diff line by line
    f.write('{"machine": %s, "results": [\n' % json.dumps(machine))
    f.write(",\n".join("  " + json.dumps(r) for r in results))
    f.write("\n]}\n")
os.replace(out + ".tmp", out)

# table: one row per name, the backends side by side
backends = []
for r in results:
    if r["backend"] not in backends:
        backends.append(r["backend"])
rows, by = [], {}
values = [r for r in results if "value" in r]
results_t = [r for r in results if "value" not in r]
for r in results_t:
    if r["name"] not in rows:
        rows.append(r["name"])
    by[(r["name"], r["backend"])] = r

def us(v):
    return f"{v / 1000:9.3f}" if isinstance(v, (int, float)) else f"{'-':>9}"

print(f"machine: {machine}")
head = f"{'name':<22}"
for b in backends:
    head += f" {b + ' p50 us':>14} {b + ' p99 us':>14}"
ratio = "eigen" in backends and "ref" in backends
if ratio:
    head += f" {'eigen/ref':>10}"
head += f" {'iters':>6}"
print(head)
for name in rows:
    line = f"{name:<22}"
    for b in backends:
        r = by.get((name, b), {})
        line += f" {us(r.get('ns_p50')):>14} {us(r.get('ns_p99')):>14}"
    if ratio:
        e, f_ = by.get((name, "eigen")), by.get((name, "ref"))
        line += f" {e['ns_p50'] / f_['ns_p50']:10.2f}" if e and f_ and f_["ns_p50"] > 0 else f" {'-':>10}"
    its = [by[(name, b)].get("iters_mean") for b in backends if (name, b) in by]
    its = [x for x in its if isinstance(x, (int, float))]
    line += f" {sum(its) / len(its):6.2f}" if its else f" {'':>6}"
    errs = sum(by[(name, b)].get("errors") or 0 for b in backends if (name, b) in by)
    print(line + (f"  {errs} call(s) returned an error" if errs else ""))
for r in values:
    print(f"{r['name']:<22} {r['value']:>14} {r.get('unit', '')}")
print(f"{len(results)} results -> {out}")
PY
