#!/usr/bin/python3
"""Runs the libFuzzer targets of tests/fuzz/fuzz.mk (README "Fuzzing").

  run_fuzz.py --bin build/fuzz/bin --out build/fuzz --targets 'a b' --seconds N [--smoke]

Each target runs for N seconds of wall time from its working corpus
(OUT/corpus/NAME, kept between runs) and its seed corpus in the tree
(tests/fuzz/corpus/NAME), with its dictionary (tests/fuzz/dict) when it has
one. A crash (any sanitizer report, a leak, an abort, a timeout of 10 s or
an input above 2 GB RSS) leaves its input in OUT/artifacts/NAME/ and the
target is started again for the rest of its time, so that `crashes` counts
every crash found. Writes OUT/fuzz.json (OUT/fuzz-smoke.json with --smoke):
per target name, execs, crashes, corpus (inputs in the working corpus),
seconds, execs_per_s and the crashes' inputs and sanitizer summaries.

--smoke (make test): a fresh working corpus, the seed corpus run first, then
fuzzing with a fixed seed, for the few seconds given.

--execs N ends a target after N inputs if that comes before its time.

Exit status 0 when no target crashed, 1 otherwise.

UBSan runs with the suppressions of tests/fuzz/ubsan.supp: each names an
open, reported bug in a file this harness does not own, so that the other
targets' runs go on; it is removed with the fix.
"""
import argparse
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
DICTS = {
    "scenario": "scenario.dict",
    "conf_camera": "conf_camera.dict",
    "co_master": "canopen.dict",
    "drive402": "canopen.dict",
    "plant_cli": "plant_cli.dict",
}
# The largest seed is a roi_frame_t sequence (lcm, 82 KB); every input above this is cut.
MAX_LEN = {"lcm": 100000, "pil_wire": 21000}


def env():
    e = dict(os.environ)
    e["ASAN_OPTIONS"] = "detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
    e["UBSAN_OPTIONS"] = "print_stacktrace=1:halt_on_error=1:suppressions=" + os.path.join(HERE, "ubsan.supp")
    if os.path.exists("/usr/bin/llvm-symbolizer"):
        e["ASAN_SYMBOLIZER_PATH"] = "/usr/bin/llvm-symbolizer"
    return e


def count_files(d):
    return sum(1 for n in os.listdir(d) if os.path.isfile(os.path.join(d, n))) if os.path.isdir(d) else 0


def summary_of(log):
    """The sanitizer's SUMMARY line, or libFuzzer's reason (deadly signal, leak, timeout)."""
    for pat in (r"SUMMARY: .*", r"==\d+== ?ERROR: libFuzzer: .*", r"ERROR: libFuzzer: .*", r"==\d+==ERROR: .*"):
        m = re.search(pat, log)
        if m:
            return m.group(0).strip()
    return "crash (no sanitizer summary)"


def run_target(name, a):
    binp = os.path.join(a.bin, "fuzz-" + name)
    seeds = os.path.join(HERE, "corpus", name)
    work = os.path.join(a.out, "smoke" if a.smoke else "corpus", name)
    arts = os.path.join(a.out, "artifacts", name)
    logs = os.path.join(a.out, "logs")
    if a.smoke and os.path.isdir(work):
        shutil.rmtree(work)
    for d in (work, arts, logs):
        os.makedirs(d, exist_ok=True)
    before = set(os.listdir(arts))
    res = {"name": name, "execs": 0, "crashes": 0, "corpus": 0, "seconds": 0.0, "runs": 0, "crash_inputs": []}
    t0 = time.monotonic()
    while True:
        left = a.seconds - (time.monotonic() - t0)
        if (left < 1 or (a.execs and res["execs"] >= a.execs)) and res["runs"] > 0:
            break
        cmd = [binp, "-max_total_time=%d" % max(1, int(left)), "-print_final_stats=1", "-timeout=10",
               "-rss_limit_mb=2048", "-artifact_prefix=" + arts + "/", "-max_len=%d" % MAX_LEN.get(name, 4096)]
        if a.execs:
            cmd.append("-runs=%d" % max(1, a.execs - res["execs"]))
        if name in DICTS:
            cmd.append("-dict=" + os.path.join(HERE, "dict", DICTS[name]))
        if a.smoke:
            cmd.append("-seed=%d" % (1 + res["runs"]))
        cmd += [work, seeds]
        log_path = os.path.join(logs, "%s%s-%d.log" % (name, "-smoke" if a.smoke else "", res["runs"]))
        with open(log_path, "w") as log:
            p = subprocess.run(["nice", "-n", str(a.nice)] + cmd, stdout=log, stderr=subprocess.STDOUT, env=env())
        with open(log_path, errors="replace") as f:
            text = f.read()
        res["runs"] += 1
        m = re.findall(r"stat::number_of_executed_units: (\d+)", text)
        if m:
            res["execs"] += int(m[-1])
        else:
            # killed before the final stats (a timeout or an OOM): the last progress line has the count
            prog = re.findall(r"^#(\d+)\s", text, re.M)
            res["execs"] += int(prog[-1]) if prog else 0
        if p.returncode != 0:
            new = sorted(set(os.listdir(arts)) - before)
            before |= set(new)
            res["crashes"] += 1
            res["crash_inputs"].append({"input": [os.path.join(arts, n) for n in new], "summary": summary_of(text),
                                        "log": log_path})
            if a.smoke:
                break
        elif time.monotonic() - t0 >= a.seconds - 1 or (a.execs and res["execs"] >= a.execs):
            break
    res["seconds"] = round(time.monotonic() - t0, 1)
    res["execs_per_s"] = round(res["execs"] / res["seconds"]) if res["seconds"] > 0 else 0
    res["corpus"] = count_files(work)
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--targets", required=True, help="space-separated target names")
    ap.add_argument("--seconds", type=int, default=60)
    ap.add_argument("--smoke", action="store_true")
    ap.add_argument("--execs", type=int, default=0, help="stop a target once it has run this many inputs (0: time only)")
    ap.add_argument("--jobs", type=int, default=1, help="targets run side by side")
    ap.add_argument("--nice", type=int, default=10)
    ap.add_argument("--json", help="default OUT/fuzz.json, OUT/fuzz-smoke.json with --smoke")
    a = ap.parse_args()
    names = a.targets.split()
    t0 = time.monotonic()
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        results = list(ex.map(lambda n: run_target(n, a), names))
    doc = {
        "seconds": a.seconds, "smoke": a.smoke, "wall_s": round(time.monotonic() - t0, 1),
        "suppressions": [l.strip() for l in open(os.path.join(HERE, "ubsan.supp")) if l.strip() and not l.startswith("#")],
        "targets": results,
        "crashes": sum(r["crashes"] for r in results),
    }
    path = a.json or os.path.join(a.out, "fuzz-smoke.json" if a.smoke else "fuzz.json")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    for r in results:
        print("fuzz%s: %-13s %10d execs (%7d/s) in %5.1f s, corpus %5d, crashes %d" %
              (" smoke" if a.smoke else "", r["name"], r["execs"], r["execs_per_s"], r["seconds"], r["corpus"],
               r["crashes"]))
        for c in r["crash_inputs"]:
            print("    %s  %s" % (" ".join(c["input"]) or "(no input written)", c["summary"]))
    print("fuzz%s: %d targets, %d crashes, %.1f s -> %s" % (" smoke" if a.smoke else "", len(results), doc["crashes"],
                                                            doc["wall_s"], path))
    return 1 if doc["crashes"] else 0


if __name__ == "__main__":
    sys.exit(main())
