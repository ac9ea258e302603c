"""Compares two lindy-run metrics.json files of one scenario and seed.

Usage: compare_metrics.py A/metrics.json B/metrics.json

In lockstep the files must be equal except the measured times (the "timing"
block), the bus names, the whole-system log's record ("log": the run's
start on the wall clock, the CAN tap's counts, which include the frames a
process sent after the other had stopped listening) and the master's count
of received frames ("rx_frames": the drives' heartbeats while it waits for
them come on the wall clock). Exits 0
when they are, 1 with the differences otherwise.
"""
import json
import sys

# Keys whose values depend on the machine's speed, the wall clock or on the transport's name.
# rx_frames, the frames lindy-ctl's master received, counts the drives' heartbeats too, and
# those come on the wall clock while the controller waits for the drives before the first
# SYNC: two runs differ by a heartbeat per drive when one waited longer (seen: 5789 against
# 5793 frames, the can.log of each run holding 100 and 104 heartbeats of the four drives).
IGNORED = {"timing", "bus", "log", "rx_frames"}


def diff(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append("%s.%s: only in %s" % (path, k, "A" if k in a else "B"))
                continue
            diff(a[k], b[k], "%s.%s" % (path, k) if path else k, out)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            diff(x, y, "%s[%d]" % (path, i), out)
    elif a != b:
        out.append("%s: %r != %r" % (path, a, b))


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    a, b = (json.load(open(p)) for p in sys.argv[1:3])
    for m, p in ((a, sys.argv[1]), (b, sys.argv[2])):
        if not m.get("telemetry_hash"):
            print("compare: %s has no telemetry_hash" % p)
            return 1
    out = []
    diff(a, b, "", out)
    print("compare: telemetry_hash %s vs %s; buses %s vs %s; %d cycles"
          % (a["telemetry_hash"], b["telemetry_hash"], a.get("bus"), b.get("bus"), a.get("cycles", -1)))
    if a.get("bus") == b.get("bus"):
        out.append("bus: both runs used %s; the comparison needs two transports" % a.get("bus"))
    for line in out:
        print("compare: differs: " + line)
    return 1 if out else 0


if __name__ == "__main__":
    sys.exit(main())
