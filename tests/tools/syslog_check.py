"""The checks of tests/tools/syslog_test.sh on one lindy-run directory (README "Watching a run"):

    syslog_check.py RUNDIR TYPES_DIR

RUNDIR/can.log read by python-can's log reader, RUNDIR/run.lcmlog by the LCM
Python bindings (lcm.EventLog and the generated types in TYPES_DIR),
RUNDIR/run.mcap by the mcap reader, each held against the others and against
metrics.json's "log" block and the processes' own counts. One line per check,
"ok   syslog NAME" or "FAIL syslog NAME: why"; exit 1 when one failed."""
import base64
import collections
import json
import os
import re
import struct
import sys

import can
import lcm
from mcap.reader import make_reader

RUN, TYPES = sys.argv[1], sys.argv[2]
sys.path.insert(0, TYPES)
import lindy  # noqa: E402

PERIOD_US = 2000
results = []


def check(name, cond, why=""):
    results.append(bool(cond))
    print(("ok   syslog %s" % name) if cond else ("FAIL syslog %s: %s" % (name, why)))


metrics = json.load(open(os.path.join(RUN, "metrics.json")))
ctl = json.load(open(os.path.join(RUN, "ctl.json")))
log = metrics.get("log") or {}
canm = log.get("can") or {}
cycles = ctl["cycles"]
check("metrics.log", canm.get("frames", 0) > 0 and isinstance(log.get("epoch_us"), int),
      "metrics.json has no log block with CAN frames: %s" % log)
check("nothing lost", canm.get("lost") == 0 and canm.get("kernel_dropped") == 0 and canm.get("beyond_bound") == 0
      and canm.get("plant_tx") == canm.get("from_drives") and canm.get("plant_rx", -1) >= 0
      and canm.get("plant_rx") <= canm.get("from_master") + canm.get("from_unknown"),
      "the tap's counts against the plant's: %s" % canm)

# ---- can.log: candump -L lines, python-can's reader
lines = open(os.path.join(RUN, "can.log")).read().splitlines()
pat = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]{2}){0,8}$")
bad = [ln for ln in lines if not pat.match(ln)]
check("can.log notation", lines and not bad, "%d lines not in candump -L notation, e.g. %r" % (len(bad), bad[:2]))
msgs = list(can.LogReader(os.path.join(RUN, "can.log")))
check("can.log python-can", len(msgs) == len(lines) == canm.get("frames"),
      "python-can read %d frames of %d lines, metrics.json says %s" % (len(msgs), len(lines), canm.get("frames")))
check("can.log times", all(b.timestamp >= a.timestamp for a, b in zip(msgs, msgs[1:])), "times go back")
syncs = [m for m in msgs if m.arbitration_id == 0x080 and not m.is_extended_id]
# each SYNC k at the run's start plus k periods, to the microsecond
t0 = log.get("epoch_us", 0)
sync_us = [int(re.match(r"^\((\d+)\.(\d{6})\)", ln).group(1)) * 1000000 + int(ln[ln.index(".") + 1:ln.index(")")])
           for ln in lines if " 080#" in ln]
check("SYNC grid", len(syncs) == cycles == canm.get("syncs") and
      all(t - t0 == k * PERIOD_US for k, t in enumerate(sync_us)),
      "%d SYNCs for %d cycles, or not on the 2 ms grid from epoch_us" % (len(syncs), cycles))
count = collections.Counter(m.arbitration_id for m in msgs)
# 4 drives at 500 Hz: a TPDO1 per drive per SYNC, an RPDO1 per drive per cycle, TPDO2 every 4th SYNC
pdo_ok = all(abs(count[0x180 + n] - cycles) <= 2 and abs(count[0x200 + n] - cycles) <= 2 and
             abs(count[0x280 + n] - cycles / 4) <= 2 for n in range(1, 5))
lo, hi = cycles * 9, cycles * 13 + 1000
check("plausible counts", pdo_ok and lo <= len(msgs) <= hi,
      "%d frames for %d cycles (expected %d..%d); per COB-ID %s" % (len(msgs), cycles, lo, hi,
                                                                    {hex(k): v for k, v in sorted(count.items())}))

# ---- run.lcmlog through the LCM Python bindings
types = {"LINDY_GROUND_TRUTH": lindy.ground_truth_t, "LINDY_CTL_TELEMETRY": lindy.ctl_telemetry_t,
         "LINDY_ROI_REQUEST": lindy.roi_request_t, "LINDY_ROI_FRAME": lindy.roi_frame_t,
         "LINDY_CAN_FRAME": lindy.canbus_frame_t}
per = collections.Counter()
events, offsets, canlog, gt_q, tpdo1, frames = 0, set(), [], {}, collections.defaultdict(dict), {}
for e in lcm.EventLog(os.path.join(RUN, "run.lcmlog"), "r"):
    events += 1
    per[e.channel] += 1
    m = types[e.channel].decode(e.data) if e.channel in types else None
    if m is None:
        continue
    offsets.add(e.timestamp - m.timestamp_us)
    if e.channel == "LINDY_CAN_FRAME":
        canlog.append(m)
        if 0x181 <= m.id <= 0x184 and m.dlc >= 6:
            tpdo1[m.id - 0x180][m.timestamp_us // PERIOD_US] = struct.unpack("<i", bytes(m.data[2:6]))[0]
    elif e.channel == "LINDY_GROUND_TRUTH":
        gt_q[m.seq] = m.q
    elif e.channel == "LINDY_ROI_FRAME" and m.status == 0:
        frames[m.seq] = bytes(m.pixels[:m.w * m.h])
check("lcmlog channels", set(per) == set(types) and per["LINDY_ROI_REQUEST"] > 0 and per["LINDY_ROI_FRAME"] > 0,
      "channels %s" % dict(per))
check("lcmlog time base", offsets == {log.get("epoch_us")},
      "event time less message time is not epoch_us for every event: %s" % sorted(offsets)[:4])
same = len(canlog) == len(msgs) and all(
    c.seq == i and c.id == m.arbitration_id and bytes(c.data[:c.dlc]) == bytes(m.data) for i, (c, m) in enumerate(zip(canlog, msgs)))
check("lcmlog CAN = can.log", same, "%d LINDY_CAN_FRAME events against %d can.log lines, or their content differs"
      % (len(canlog), len(msgs)))
origins = collections.Counter(c.origin for c in canlog)
check("origins", origins[1] == canm.get("from_master") and origins[2] == canm.get("from_drives"),
      "origins %s against metrics %s" % (dict(origins), canm))


# The TPDO1 of SYNC k carries the encoder at t_k: the positions fit the ground truth's q of the same
# cycle to the encoder's quantization, and a cycle earlier or later by far worse.
def fit_residual(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    a = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    return max(abs(y - (a * (x - mx) + my)) for x, y in zip(xs, ys))


aligned = True
detail = []
for n in range(1, 5):
    res = {}
    for shift in (-1, 0, 1):
        ks = [k for k in tpdo1[n] if k + shift in gt_q]
        res[shift] = fit_residual([gt_q[k + shift][n - 1] for k in ks], [tpdo1[n][k] for k in ks]) if len(ks) > 100 else None
    detail.append(res)
    aligned = aligned and None not in res.values() and res[0] <= 2 and res[0] * 10 < min(res[-1], res[1])
check("TPDO1 on its cycle", aligned, "position residuals (increments) by cycle shift, per drive: %s" % detail)

# ---- run.mcap through the mcap reader
expect = {"/lindy/ground_truth": ("lindy.ground_truth_t", per["LINDY_GROUND_TRUTH"]),
          "/lindy/telemetry": ("lindy.ctl_telemetry_t", per["LINDY_CTL_TELEMETRY"]),
          "/lindy/roi_request": ("lindy.roi_request_t", per["LINDY_ROI_REQUEST"]),
          "/lindy/roi_frame": ("lindy.roi_frame_t", per["LINDY_ROI_FRAME"]),
          "/lindy/can": ("lindy.canbus_frame_t", per["LINDY_CAN_FRAME"]),
          "/camera/roi": ("foxglove.RawImage", len(frames)),
          "/pose/true": ("foxglove.PoseInFrame", per["LINDY_GROUND_TRUTH"]),
          "/pose/estimate": ("foxglove.PoseInFrame", per["LINDY_CTL_TELEMETRY"]),
          "/pose/reference": ("foxglove.PoseInFrame", per["LINDY_CTL_TELEMETRY"])}
mcap_path = os.path.join(RUN, "run.mcap")
if not os.path.exists(mcap_path):
    check("run.mcap", False, "no %s (metrics.json log.mcap_note: %s)" % (mcap_path, log.get("mcap_note")))
else:
    with open(mcap_path, "rb") as f:
        r = make_reader(f)
        s = r.get_summary()
        got = {ch.topic: (s.schemas[ch.schema_id].name, s.statistics.channel_message_counts.get(cid, 0))
               for cid, ch in s.channels.items()}
        enc = {(s.schemas[ch.schema_id].encoding, ch.message_encoding) for ch in s.channels.values()}
        check("mcap channels and counts", got == expect, "got %s, expected %s" % (got, expect))
        check("mcap encodings", enc == {("jsonschema", "json")}, "encodings %s" % enc)
        images, poses, cans, schemas_ok = 0, 0, 0, True
        pixels = set(frames.values())
        for schema, ch, msg in r.iter_messages(topics=["/camera/roi", "/pose/true", "/lindy/can"]):
            d = json.loads(msg.data)
            props = set(json.loads(schema.data)["properties"])
            schemas_ok = schemas_ok and set(d) <= props
            if ch.topic == "/camera/roi":
                px = base64.b64decode(d["data"])
                images += d["encoding"] == "mono8" and d["step"] == d["width"] and len(px) == d["width"] * d["height"] \
                    and px in pixels
            elif ch.topic == "/pose/true":
                q = d["pose"]["orientation"]
                poses += abs(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2 - 1) < 1e-9 and d["frame_id"] == "base"
            else:
                c = canlog[cans]
                cans += d["id"] == c.id and d["data"] == list(bytes(c.data[:c.dlc])) and msg.log_time == (t0 + c.timestamp_us) * 1000
        check("mcap images", images == len(frames) > 0, "%d of %d RawImage messages are the log's frames" % (images, len(frames)))
        check("mcap poses", poses == per["LINDY_GROUND_TRUTH"], "%d sound PoseInFrame messages" % poses)
        check("mcap CAN", cans == len(canlog), "%d of %d CAN messages match the log" % (cans, len(canlog)))
        check("mcap schemas", schemas_ok, "a message has fields its schema does not name")

print("syslog-check: %d passed, %d failed" % (sum(results), len(results) - sum(results)))
sys.exit(0 if all(results) else 1)
