"""python-can and python-canopen on lindy's loopback CAN bus, through the
python-can interface "lindy" (python/lindy_can), against the C side.

Usage: pycan_test.py --bus loopback:GROUP:PORT --lcm-url URL --plant PLANT --candump CANDUMP --cansend CANSEND --eds EDS --out DIR

  (a) lindy-candump (C) and can.Bus(interface="lindy") on one bus: frames of
      every kind (11- and 29-bit, RTR, error) sent from Python are printed by
      lindy-candump as sent, and frames lindy-cansend sends arrive in Python
      with their flags;
  (b) lindy-plant's four drives (nodes 1..4, real time, no master) with
      python-canopen over interface "lindy": boot-up of every node, identity
      0x1018 and device type 0x1000 by SDO against the EDS, SDO writes read
      back (0x6087 on node 1, 0x1017 on node 2, whose heartbeat period
      follows), range errors answered with SDO aborts and the value kept,
      NMT start, stop, pre-operational, reset communication and reset node
      seen in the heartbeats and in what the drive reads back afterwards;
  (c) `python -m can.logger -i lindy -c BUS` for a second logs every
      drive's heartbeat at its period.
Prints "ok    ..." / "FAIL  ..." per check and "pycan: N passed, M failed".
"""
import argparse
import os
import re
import signal
import statistics
import subprocess
import sys
import threading
import time

import can
import canopen

from lindy_can import LindyBus

NODES = (1, 2, 3, 4)
HB_MS = 100  # the drives' 0x1017 default (EDS)
HB_FAST_MS = 50
SLOPE = 1234  # 0x6087, per mille of the rated torque per second


class Checks:
    def __init__(self):
        self.passed, self.failed = 0, 0

    def check(self, ok, what):
        print("%s %s" % ("ok   " if ok else "FAIL ", what), flush=True)
        if ok:
            self.passed += 1
        else:
            self.failed += 1
        return ok


class Recorder(can.Listener):
    """Every frame the network receives, with its kernel timestamp."""

    def __init__(self):
        self.frames = []
        self.cond = threading.Condition()

    def on_message_received(self, msg):
        with self.cond:
            self.frames.append((msg.timestamp, msg.arbitration_id, bytes(msg.data)))
            self.cond.notify_all()

    def wait(self, pred, timeout, since=0.0):
        """The first frame at or after since that pred accepts, or None after timeout."""
        end = time.monotonic() + timeout
        with self.cond:
            while True:
                for f in self.frames:
                    if f[0] >= since and pred(f):
                        return f
                left = end - time.monotonic()
                if left <= 0:
                    return None
                self.cond.wait(left)

    def heartbeats(self, node, since, until):
        with self.cond:
            return [f for f in self.frames if f[1] == 0x700 + node and since <= f[0] <= until]


def hb_state(rec, node, since, want, timeout=2.0):
    """The NMT state in node's heartbeat after one that said want (sent after
    since) has arrived: want while the node keeps it. A heartbeat that was on
    its way when a command went out cannot pass for the answer. Without a
    heartbeat saying want in timeout, the latest state seen (or None)."""
    def is_hb(f):
        return f[1] == 0x700 + node and len(f[2]) == 1
    f = rec.wait(lambda f: is_hb(f) and f[2][0] == want, timeout, since)
    if f is not None:
        f = rec.wait(is_hb, timeout, f[0] + 1e-6)
    else:
        seen = [g for g in rec.heartbeats(node, since, time.time()) if len(g[2]) == 1]
        f = seen[-1] if seen else None
    return None if f is None else f[2][0]


def abort_code(fn):
    """The SDO abort code fn() raised, or None when it did not raise one."""
    try:
        fn()
    except canopen.SdoAbortedError as e:
        return e.code
    return None


#---------------------------------------------------------------- (a) against lindy-candump

def candump_interop(args, ck):
    dump = subprocess.Popen([args.candump, "-v", "-n", "4", args.bus], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    bus = can.Bus(interface="lindy", channel=args.bus)
    try:
        # lindy-candump -v names the bus once it is open
        opened = dump.stderr.readline()
        ck.check(args.bus in opened, "lindy-candump opened %s: %s" % (args.bus, opened.strip()))
        sent = [(can.Message(arbitration_id=0x123, data=b"\xde\xad", is_extended_id=False), "123#DEAD"),
                (can.Message(arbitration_id=0x1ABCDEF0, data=bytes.fromhex("1122334455667788")),
                 "1ABCDEF0#1122334455667788"),
                (can.Message(arbitration_id=0x7FF, is_remote_frame=True, dlc=4, is_extended_id=False), "7FF#R4"),
                (can.Message(arbitration_id=0x004, is_error_frame=True, data=bytes(8)), "20000004#0000000000000000")]
        for m, _ in sent:
            bus.send(m)
        out, _ = dump.communicate(timeout=5)
        got = [ln.split()[-1] for ln in out.splitlines() if ln.strip()]
        ck.check(got == [t for _, t in sent], "Python -> lindy-candump: %s" % got)

        # id, extended, remote, error, data, dlc
        want = [("12345678#0102", "12345678 X - - 0102 2"), ("321#R2", "321 - R - - 2"), ("000#", "0 - - - - 0")]
        for text, _ in want:
            subprocess.run([args.cansend, args.bus, text], check=True, timeout=5)
        seen = []
        for _ in want:
            m = bus.recv(2)
            seen.append(None if m is None else "%X %s %s %s %s %d" % (
                m.arbitration_id, "X" if m.is_extended_id else "-", "R" if m.is_remote_frame else "-",
                "E" if m.is_error_frame else "-", bytes(m.data).hex() or "-", m.dlc))
        ck.check(seen == [v for _, v in want], "lindy-cansend -> Python (id, X, R, E, data, dlc): %s" % seen)
        st = bus.stats
        ck.check((st.tx, st.rx, st.rx_own, st.rx_malformed) == (4, 3, 4, 0),
                 "bus counters: tx %d, rx %d, own dropped %d, malformed %d" % (st.tx, st.rx, st.rx_own, st.rx_malformed))
    finally:
        bus.shutdown()
        if dump.poll() is None:
            dump.kill()
            dump.wait()


#---------------------------------------------------------------- (b) python-canopen and the drives

def start_plant(args, log):
    cmd = [args.plant, "--source", "can", "--can-bus", args.bus, "--mode", "realtime", "--duration", "120",
           "--camera", "off", "--lcm-url", args.lcm_url, "-q"]
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop_plant(plant):
    if plant.poll() is not None:
        return
    os.killpg(plant.pid, signal.SIGTERM)
    try:
        plant.wait(10)
    except subprocess.TimeoutExpired:
        os.killpg(plant.pid, signal.SIGKILL)
        plant.wait()


def canopen_drives(args, ck, plant_log):
    network = canopen.Network()
    rec = Recorder()
    network.listeners.append(rec)
    network.connect(interface="lindy", channel=args.bus)
    plant = None
    try:
        ck.check(isinstance(network.bus, LindyBus), "canopen.Network.connect(interface='lindy'): %s" % network.bus)
        nodes = {n: network.add_node(n, args.eds) for n in NODES}
        t0 = time.time()
        plant = start_plant(args, plant_log)
        booted = [n for n in NODES if rec.wait(lambda f, n=n: f[1] == 0x700 + n and f[2] == b"\x00", 15, t0)]
        ck.check(booted == list(NODES), "boot-up message of nodes %s" % booted)
        states = [hb_state(rec, n, t0, 0x7F) for n in NODES]
        ck.check(states == [0x7F] * 4, "heartbeat after boot-up: pre-operational on every node %s" % states)
        if booted != list(NODES):
            return
        identity(nodes, ck)
        sdo_parameters(nodes, rec, ck)
        nmt(network, nodes, rec, ck)
        logger(args, ck)
        st = network.bus.stats
        ck.check(st.rx_malformed == 0 and st.rx_errors == 0 and st.rx_own == st.tx and st.tx > 0,
                 "bus counters: tx %d, own dropped %d, rx %d, malformed %d, rx errors %d"
                 % (st.tx, st.rx_own, st.rx, st.rx_malformed, st.rx_errors))
    finally:
        if plant is not None:
            stop_plant(plant)
        network.disconnect()


def identity(nodes, ck):
    for n, node in nodes.items():
        od = node.object_dictionary
        dev = node.sdo[0x1000].raw
        ids = [node.sdo[0x1018][s].raw for s in (1, 2, 3, 4)]
        want = [od[0x1018][s].default for s in (1, 2, 3, 4)]
        ck.check(dev == od[0x1000].default == 0x00020192 and ids == want and ids[3] == n,
                 "node %d by SDO: device type 0x%08X, identity vendor 0x%X product 0x%X revision %d serial %d"
                 " (EDS %s)" % (n, dev, ids[0], ids[1], ids[2], ids[3], ["0x%X" % v for v in want]))


def sdo_parameters(nodes, rec, ck):
    n1, n2 = nodes[1], nodes[2]
    slope0 = n1.sdo[0x6087].raw
    n1.sdo[0x6087].raw = SLOPE
    back, other = n1.sdo[0x6087].raw, n2.sdo[0x6087].raw
    ck.check(back == SLOPE != slope0 and other == slope0,
             "SDO 0x6087 node 1: %d -> wrote %d, reads %d; node 2 keeps %d" % (slope0, SLOPE, back, other))
    cases = [(0x6087, 0, 0x06090032, "0 (value too low)"), (0x6007, 4, 0x06090031, "4 (value too high)"),
             (0x6007, -1, 0x06090030, "-1 (invalid value)"), (0x6060, 1, 0x06090030, "1 (mode not supported)")]
    for index, value, code, what in cases:
        before = n1.sdo[index].raw

        def write(index=index, value=value):
            n1.sdo[index].raw = value
        got = abort_code(write)
        after = n1.sdo[index].raw
        ck.check(got == code and after == before,
                 "SDO 0x%04X = %s: abort %s, value kept %s" % (index, what, got and "0x%08X" % got, after))
    got = abort_code(lambda: n1.sdo.download(0x1000, 0, (1).to_bytes(4, "little")))
    ck.check(got == 0x06010002, "SDO write of read-only 0x1000: abort %s" % (got and "0x%08X" % got))
    got = abort_code(lambda: n1.sdo.upload(0x2000, 0))
    ck.check(got == 0x06020000, "SDO read of absent 0x2000: abort %s" % (got and "0x%08X" % got))

    # The heartbeat period follows 0x1017, on node 2 only.
    n2.sdo[0x1017].raw = HB_FAST_MS
    t = time.time()
    back = n2.sdo[0x1017].raw
    time.sleep(1.0)
    periods = {}
    for n in (1, 2):
        hb = [f[0] for f in rec.heartbeats(n, t + 0.15, time.time())]
        periods[n] = statistics.median(b - a for a, b in zip(hb, hb[1:])) * 1000 if len(hb) > 2 else None
    ok = back == HB_FAST_MS and periods[2] is not None and periods[1] is not None
    ck.check(ok and abs(periods[2] - HB_FAST_MS) < 10 and abs(periods[1] - HB_MS) < 10,
             "SDO 0x1017 node 2 = %d ms, reads %d: heartbeat period node 2 %s ms, node 1 %s ms"
             % (HB_FAST_MS, back, periods[2] and round(periods[2], 1), periods[1] and round(periods[1], 1)))


def nmt(network, nodes, rec, ck):
    t = time.time()
    nodes[1].nmt.state = "OPERATIONAL"
    states = [hb_state(rec, n, t, 0x05 if n == 1 else 0x7F) for n in NODES]
    ck.check(states == [0x05, 0x7F, 0x7F, 0x7F] and nodes[1].nmt.state == "OPERATIONAL",
             "NMT start node 1: heartbeats %s, python-canopen says %s" % (states, nodes[1].nmt.state))
    for cmd, code, name in (("STOPPED", 0x04, "stop"), ("PRE-OPERATIONAL", 0x7F, "pre-operational")):
        t = time.time()
        network.nmt.state = cmd  # node 0: every node
        states = [hb_state(rec, n, t, code) for n in NODES]
        ck.check(states == [code] * 4 and all(nodes[n].nmt.state == cmd for n in NODES),
                 "NMT %s, all nodes: heartbeats %s" % (name, states))

    # Reset communication: a new boot-up, 0x1017 back to its default; reset node also 0x6087.
    for node, cmd, index, want in ((nodes[2], "RESET COMMUNICATION", 0x1017, HB_MS),
                                   (nodes[1], "RESET", 0x6087, None)):
        before = node.sdo[index].raw
        t = time.time()
        node.nmt.state = cmd
        boot = rec.wait(lambda f, n=node.id: f[1] == 0x700 + n and f[2] == b"\x00", 2, t)
        state = hb_state(rec, node.id, (boot or (t,))[0] + 1e-6, 0x7F)
        after = node.sdo[index].raw
        default = node.object_dictionary[index].default if want is None else want
        ck.check(boot is not None and state == 0x7F and after == default and before != default,
                 "NMT %s node %d: boot-up %s, then state 0x%02X; 0x%04X %d -> %d"
                 % (cmd.lower(), node.id, "seen" if boot else "missing", state or 0, index, before, after))


#---------------------------------------------------------------- (c) python -m can.logger

def logger(args, ck):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    p = subprocess.Popen([sys.executable, "-m", "can.logger", "-i", "lindy", "-c", args.bus], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=env)
    try:
        first = p.stdout.readline()
        t0 = time.time()
        time.sleep(1.0)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=10)
        t1 = time.time()
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    ck.check(p.returncode == 0 and "LindyBus" in first and args.bus in first,
             "can.logger -i lindy: exit %s, '%s'" % (p.returncode, first.strip()))
    rows = re.findall(r"Timestamp:\s*([0-9.]+)\s+ID:\s*([0-9a-fA-F]+)", out)
    per_node = {n: [float(ts) for ts, i in rows if int(i, 16) == 0x700 + n] for n in NODES}
    counts = {n: len(v) for n, v in per_node.items()}
    in_window = all(t0 - 1 <= ts <= t1 for v in per_node.values() for ts in v)
    ck.check(all(c >= 7 for c in counts.values()) and in_window,
             "can.logger logged %d frames in about 1 s, heartbeats per node %s, timestamps in the run's window"
             % (len(rows), counts))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    for a in ("--bus", "--lcm-url", "--plant", "--candump", "--cansend", "--eds", "--out"):
        ap.add_argument(a, required=True)
    args = ap.parse_args()
    ck = Checks()
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "plant.log"), "w") as plant_log:
        for part in (lambda: candump_interop(args, ck), lambda: canopen_drives(args, ck, plant_log)):
            try:
                part()
            except (can.CanError, canopen.SdoAbortedError, canopen.SdoCommunicationError, subprocess.SubprocessError,
                    OSError, ValueError, RuntimeError) as e:
                ck.check(False, "raised %s: %s" % (type(e).__name__, e))
    print("pycan-plant: %d passed, %d failed" % (ck.passed, ck.failed))
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
