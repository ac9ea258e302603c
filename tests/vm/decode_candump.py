"""Decodes a `candump -L` capture of a lindy HIL run with the shipped EDS
(python-canopen's EDS reader) and checks it.

Usage: decode_candump.py CAPTURE.log EDS --nodes 1,2,3,4 --cycles N

Checks, from the capture alone plus the EDS:
  - every frame is a known COB-ID of CiA 301 for these nodes (NMT, SYNC, EMCY,
    the PDOs the EDS defines, SDO, heartbeat) or the master's heartbeat
    (0x700 + --master-id), and each PDO has the length of its EDS mapping;
  - the master's heartbeat: state operational, every --master-hb-ms of the
    controller's clock (in lockstep a SYNC count), and every drive told by
    SDO to watch it (0x1016:01 = master id << 16 | a time beyond the period);
  - SYNC: N frames (one per controller cycle), and its period in plant time
    is 2 ms: the drives' heartbeats run on the plant's clock, every 0x1017 ms
    (the value the master writes by SDO in the capture), so the SYNCs counted
    between two heartbeats of a node give the period;
  - the PDO pattern per SYNC: one RPDO1 from the master and one TPDO1 from
    each drive per SYNC, TPDO2 every 0x1801:02 SYNCs at the phase 0x1801:06;
  - the DS402 enable sequence of each drive, decoded with the EDS mappings:
    controlwords shutdown (0x06), switch on (0x07), enable operation (0x0F) in
    that order, statusword states switch on disabled -> ready to switch on ->
    switched on -> operation enabled, each after its command, and no torque
    before operation enabled.
Prints what it found; exits 0 when every check holds, 1 otherwise.
"""
import argparse
import re
import sys

import canopen

LINE = re.compile(r"^\((\d+\.\d+)\)\s+(\S+)\s+([0-9A-Fa-f]{3}|[0-9A-Fa-f]{8})#(R\d?|[0-9A-Fa-f]*)\s*$")
SW_STATES = [  # (mask, value, name), python-canopen's p402 table order
    (0x4F, 0x00, "not ready to switch on"),
    (0x4F, 0x40, "switch on disabled"),
    (0x6F, 0x21, "ready to switch on"),
    (0x6F, 0x23, "switched on"),
    (0x6F, 0x27, "operation enabled"),
    (0x4F, 0x0F, "fault reaction active"),
    (0x4F, 0x08, "fault"),
    (0x6F, 0x07, "quick stop active"),
]
ENABLE_STATES = ["switch on disabled", "ready to switch on", "switched on", "operation enabled"]
ENABLE_CWS = [0x06, 0x07, 0x0F]


def sw_state(sw):
    for mask, val, name in SW_STATES:
        if sw & mask == val:
            return name
    return "unknown"


def parse(path):
    frames = []
    for n, line in enumerate(open(path), 1):
        m = LINE.match(line)
        if not m:
            if line.strip():
                raise SystemExit("decode: %s:%d: not candump -L notation: %r" % (path, n, line))
            continue
        t, _, ident, data = m.groups()
        if data.startswith("R"):
            raise SystemExit("decode: %s:%d: RTR frame, not used by this stack" % (path, n))
        frames.append((float(t), int(ident, 16), bytes.fromhex(data)))
    return frames


def pdo_layout(od, comm, mapping):
    """(cob_id, transmission type, sync start, [(index, sub, bytes)]) from the EDS."""
    c, m = od[comm], od[mapping]
    ents = []
    for s in range(1, m[0].default + 1):
        v = m[s].default
        ents.append((v >> 16, (v >> 8) & 0xFF, (v & 0xFF) // 8))
    start = c[6].default if 6 in c else 0
    return c[1].default & 0x7FF, c[2].default, start, ents


def unpack(od, ents, data):
    vals, off = {}, 0
    for index, sub, size in ents:
        var = od[index] if sub == 0 else od[index][sub]
        vals[index] = var.decode_raw(data[off:off + size])
        off += size
    return vals


class Checker:
    def __init__(self):
        self.failed = []

    def check(self, ok, what):
        print("decode: %s %s" % ("ok  " if ok else "FAIL", what))
        if not ok:
            self.failed.append(what)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("capture")
    ap.add_argument("eds")
    ap.add_argument("--nodes", default="1,2,3,4")
    ap.add_argument("--cycles", type=int, required=True, help="controller cycles of the run (metrics.json)")
    ap.add_argument("--period-ms", type=float, default=2.0)
    ap.add_argument("--master-id", type=int, default=127, help="the master's node id (its heartbeat 0x700 + id)")
    ap.add_argument("--master-hb-ms", type=float, default=100.0, help="the master's heartbeat period")
    a = ap.parse_args()
    nodes = [int(x) for x in a.nodes.split(",")]
    frames = parse(a.capture)
    ck = Checker()
    ck.check(len(frames) > 0, "%d frames in %s" % (len(frames), a.capture))

    ods = {n: canopen.objectdictionary.import_od(a.eds, n) for n in nodes}
    lay = {}
    for n, od in ods.items():
        lay[n] = {"rpdo1": pdo_layout(od, 0x1400, 0x1600), "tpdo1": pdo_layout(od, 0x1800, 0x1A00),
                  "tpdo2": pdo_layout(od, 0x1801, 0x1A01)}
    known = {0x000: "nmt", 0x080: "sync", 0x700 + a.master_id: "master heartbeat"}
    for n in nodes:
        known.update({0x080 + n: "emcy", 0x580 + n: "sdo_tx", 0x600 + n: "sdo_rx", 0x700 + n: "heartbeat"})
        for name, (cob, _, _, _) in lay[n].items():
            known[cob] = name
    print("decode: PDO ids from the EDS: " + ", ".join(
        "node %d %s" % (n, " ".join("%s 0x%03X" % (k, v[0]) for k, v in sorted(lay[n].items()))) for n in nodes))

    unknown = [(t, i) for t, i, _ in frames if i not in known]
    ck.check(not unknown, "every COB-ID is a CiA 301 object of nodes %s (unknown: %s)"
             % (a.nodes, sorted({"0x%X" % i for _, i in unknown})[:8]))
    bad_len = []
    for _, i, d in frames:
        kind = known.get(i, "")
        if kind.startswith(("rpdo", "tpdo")):
            n = (i & 0x7F)
            want = sum(e[2] for e in lay[n][kind][3])
            if len(d) != want:
                bad_len.append("0x%X dlc %d != %d" % (i, len(d), want))
    ck.check(not bad_len, "PDO lengths match the EDS mappings %s" % bad_len[:4])
    emcy = [(i, d.hex()) for _, i, d in frames if known.get(i) == "emcy"]
    ck.check(not emcy, "no EMCY frames %s" % emcy[:4])

    # SYNC count and its period on the plant's clock, from the heartbeats.
    sync_idx = [k for k, (_, i, _) in enumerate(frames) if i == 0x080]
    ck.check(len(sync_idx) == a.cycles, "SYNC frames: %d, controller cycles: %d" % (len(sync_idx), a.cycles))
    hb_ms = {}
    for _, i, d in frames:
        if 0x601 <= i <= 0x67F and len(d) == 8 and d[0] in (0x2B, 0x2F, 0x23) and d[1:4] == bytes([0x17, 0x10, 0]):
            hb_ms[i - 0x600] = d[4] | d[5] << 8
    for n in nodes:
        hb = hb_ms.get(n, ods[n][0x1017].default)
        pos = [k for k, (_, i, d) in enumerate(frames) if i == 0x700 + n and d != b"\x00"]
        gaps = []
        for p, q in zip(pos, pos[1:]):
            gaps.append(sum(1 for s in sync_idx if p < s < q))
        # Heartbeats are sent by process() on the period after a SYNC, so
        # the count between two of them is hb/period, give or take one SYNC.
        full = gaps[1:-1] if len(gaps) > 2 else gaps
        if not full:
            ck.check(False, "node %d: too few heartbeats to measure the SYNC period" % n)
            continue
        mean = sum(full) / len(full)
        period = hb / mean
        ck.check(abs(period - a.period_ms) <= 0.02 * a.period_ms,
                 "node %d: SYNC period %.3f ms on the plant clock (heartbeat %d ms / %.2f SYNCs between heartbeats)"
                 % (n, period, hb, mean))
    # The master's heartbeat [CiA 301]: state operational, every master_hb_ms of the controller's
    # clock, which in lockstep is the SYNC count; the drives watch it (0x1016:01 by SDO).
    mhb = [k for k, (_, i, _) in enumerate(frames) if i == 0x700 + a.master_id]
    ck.check(len(mhb) > 1 and all(frames[k][2] == b"\x05" for k in mhb),
             "%d master heartbeats 0x%03X, each operational" % (len(mhb), 0x700 + a.master_id))
    mgaps = [sum(1 for s in sync_idx if p < s < q) for p, q in zip(mhb, mhb[1:])]
    want = round(a.master_hb_ms / a.period_ms)
    ck.check(bool(mgaps) and all(g == want for g in mgaps[1:]),
             "master heartbeat every %d SYNCs (%s)" % (want, sorted(set(mgaps))))
    w1016 = {i - 0x600: d[4] | d[5] << 8 | d[6] << 16 for _, i, d in frames
             if 0x601 <= i <= 0x67F and len(d) == 8 and d[0] == 0x23 and d[1:4] == bytes([0x16, 0x10, 1])}
    ck.check(all(w1016.get(n, 0) >> 16 == a.master_id and (w1016[n] & 0xFFFF) > a.master_hb_ms for n in nodes),
             "every drive set to watch the master's heartbeat (0x1016:01 %s)"
             % ", ".join("0x%06X" % w1016.get(n, 0) for n in nodes))
    wall = [frames[b][0] - frames[a_][0] for a_, b in zip(sync_idx, sync_idx[1:])]
    if wall:
        print("decode: wall-clock SYNC interval in this lockstep run: mean %.2f ms, max %.2f ms (not checked)"
              % (1e3 * sum(wall) / len(wall), 1e3 * max(wall)))

    # Per SYNC interval: RPDO1 before each SYNC (it latches there), TPDOs after.
    for n in nodes:
        r1, t1, t2 = lay[n]["rpdo1"][0], lay[n]["tpdo1"][0], lay[n]["tpdo2"][0]
        every, start = lay[n]["tpdo2"][1], lay[n]["tpdo2"][2]
        first_t1 = next((k for k, f in enumerate(frames) if f[1] == t1), None)
        if first_t1 is None:
            ck.check(False, "node %d: no TPDO1 at all" % n)
            continue
        bounds = [s for s in sync_idx if s < first_t1][-1:] + [s for s in sync_idx if s > first_t1]
        t1_bad, r1_bad, t2_at = 0, 0, []
        for j, (s, e) in enumerate(zip(bounds, bounds[1:] + [len(frames)])):
            ids = [frames[k][1] for k in range(s + 1, e)]
            t1_bad += ids.count(t1) != 1
            if e < len(frames):
                r1_bad += ids.count(r1) != 1
            if t2 in ids:
                t2_at.append(j + 1)  # SYNCs counted from the first in operational
        ck.check(t1_bad == 0, "node %d: one TPDO1 0x%03X after each of %d SYNCs (%d intervals off)"
                 % (n, t1, len(bounds), t1_bad))
        ck.check(r1_bad == 0, "node %d: one RPDO1 0x%03X between SYNCs (%d intervals off)" % (n, r1, r1_bad))
        phase_ok = bool(t2_at) and all((c - start) % every == 0 for c in t2_at) and \
            all(b - a_ == every for a_, b in zip(t2_at, t2_at[1:]))
        ck.check(phase_ok, "node %d: TPDO2 0x%03X every %d SYNCs at start value %d (%d sent, first at SYNC %s)"
                 % (n, t2, every, start, len(t2_at), t2_at[:1]))

    # DS402 enable sequence from the decoded PDOs.
    for n in nodes:
        od = ods[n]
        cws, states, oe_at, cw_at, torque_before = [], [], None, {}, []
        for k, (_, i, d) in enumerate(frames):
            if i == lay[n]["rpdo1"][0]:
                v = unpack(od, lay[n]["rpdo1"][3], d)
                cw = v[0x6040]
                if not cws or cws[-1] != cw:
                    cws.append(cw)
                    cw_at.setdefault(cw, k)
                if oe_at is None and v.get(0x6071, 0) != 0:
                    torque_before.append(v[0x6071])
            elif i == lay[n]["tpdo1"][0]:
                st = sw_state(unpack(od, lay[n]["tpdo1"][3], d)[0x6041])
                if not states or states[-1][0] != st:
                    states.append((st, k))
                    if st == "operation enabled" and oe_at is None:
                        oe_at = k
        seq = [s for s, _ in states]
        print("decode: node %d: controlwords %s; states %s" % (n, " ".join("0x%02X" % c for c in cws[:6]),
                                                               " -> ".join(seq[:6])))
        ck.check(cws[:3] == ENABLE_CWS, "node %d: controlwords start 0x06, 0x07, 0x0F" % n)
        ck.check(seq[:4] == ENABLE_STATES, "node %d: states %s" % (n, " -> ".join(ENABLE_STATES)))
        order = len(states) >= 4 and all(c in cw_at for c in ENABLE_CWS) and \
            cw_at[0x06] < states[1][1] and cw_at[0x07] < states[2][1] and cw_at[0x0F] < states[3][1]
        ck.check(order, "node %d: each state follows its command" % n)
        ck.check(not torque_before, "node %d: no torque set-point before operation enabled %s" % (n, torque_before[:4]))

    print("decode: %d checks failed" % len(ck.failed))
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
