"""python-canopen (PyPI) as an independent CANopen master of lindy's emulated
CiA 402 drive, on a real SocketCAN bus.

Usage: canopen_master.py --bus vcan0 --eds EDS --plant build/bin/lindy-plant --out DIR

Starts `lindy-plant --source can --mode realtime` (its four drives, nodes
1..4) on the bus and, with python-canopen's BaseNode402 for node 1 and the
shipped EDS:
  - waits for the boot-up message, NMT pre-operational from the heartbeat;
  - SDO reads of 0x6041, 0x6064, 0x6076, checked against the EDS and the
    DS402 state;
  - setup_402_state_machine(): the PDO configuration read back by SDO must be
    the EDS's (COB-IDs, transmission types, mappings);
  - a segmented SDO download (force_segment), read back;
  - NMT start, RPDO1 sent periodically; a TPDO that allows RTR (COB-ID bit
    30 clear) must answer a remote request; then python-canopen's SYNC
    producer;
  - op_mode = CYCLIC SYNCHRONOUS TORQUE and the DS402 enable through the p402
    profile (state = 'OPERATION ENABLED');
  - CST torque set-points over RPDO1 (0x6071): TPDO1 and TPDO2 keep coming and
    the torque actual 0x6077 in TPDO2 follows each set-point;
  - quick stop: 0x1014 (COB-ID EMCY) read back, a torque slope 0x6087
    written by SDO, `state = 'QUICK STOP ACTIVE'` from a set-point (the drive
    ramps its torque to zero with that slope and reports quick stop active
    meanwhile), then SWITCH ON DISABLED reached by the drive itself (0x605A =
    2), the torque actual 0, and p402 enabling it again;
  - an RPDO loss: the drive raises EMCY 0x8250 and FAULT, python-canopen's
    reset_from_fault() brings it back to OPERATION ENABLED;
  - disable (state = 'SWITCH ON DISABLED') and NMT stop seen in the heartbeat.
Prints "master: ok ..." / "master: FAIL ..." per check and a closing line;
exits 0 when every check passed.
"""
import argparse
import os
import signal
import subprocess
import sys
import time

import can
import canopen
from canopen.profiles.p402 import BaseNode402

NODE = 1
SYNC_S = 0.1        # SYNC and RPDO period, wall clock (see TIME_SCALE)
SETPOINTS = (100, -150, 250, 0)   # per mille of the rated torque 0x6076
QS_SETPOINT = 250   # per mille: the torque the quick stop ramps down from
QS_SLOPE = 500      # 0x6087, per mille per second: a ramp of 0.5 s of plant time, several SYNCs
# Under TCG the realtime plant reaches about 0.04 of real time, so the drive
# answers once per about 50 ms of wall time and its heartbeat (100 ms of
# plant time) comes every 2.5 s: p402's and the SDO client's timeouts, meant
# for a real drive (0.2 s for a TPDO, 0.4 s per state change, 0.3 s per SDO
# response), are scaled to match. The realtime plant takes the frames up to
# one SYNC per period, so SYNCs must come slower than its periods run, or
# the receive queue (and the SDO latency) grows without bound.
TIME_SCALE = 10.0
HEARTBEAT_WAIT_S = 8.0


class Checks:
    def __init__(self):
        self.n_ok, self.failed = 0, []

    def check(self, ok, what):
        print("master: %s %s" % ("ok  " if ok else "FAIL", what), flush=True)
        if ok:
            self.n_ok += 1
        else:
            self.failed.append(what)
        return ok


def wait_for(pred, timeout):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pred():
            return True
        time.sleep(0.005)
    return pred()


def start_plant(args, log):
    cmd = [args.plant, "--source", "can", "--can-bus", "socketcan:" + args.bus, "--mode", "realtime",
           "--duration", "600", "--camera", "off", "-q"]
    return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def tpdo_value(node, index):
    return node.tpdo_values.get(index)


def run(args, ck):
    od = canopen.objectdictionary.import_od(args.eds, NODE)
    network = canopen.Network()
    network.connect(interface="socketcan", channel=args.bus)
    node = BaseNode402(NODE, od)
    for name in ("TIMEOUT_RESET_FAULT", "TIMEOUT_SWITCH_OP_MODE", "TIMEOUT_SWITCH_STATE_FINAL",
                 "TIMEOUT_SWITCH_STATE_SINGLE", "TIMEOUT_CHECK_TPDO"):
        setattr(node, name, getattr(BaseNode402, name) * TIME_SCALE)
    node.sdo.RESPONSE_TIMEOUT *= TIME_SCALE
    network.add_node(node)
    emcys = []
    node.emcy.add_callback(lambda e: emcys.append(e.code))
    os.makedirs(args.out, exist_ok=True)
    log = open(os.path.join(args.out, "plant.log"), "w")
    plant = start_plant(args, log)
    try:
        body(network, node, od, emcys, ck)
    finally:
        for pdo in (node.rpdo[1],):
            pdo.stop()
        network.sync.stop()
        os.killpg(plant.pid, signal.SIGTERM)
        try:
            plant.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(plant.pid, signal.SIGKILL)
        network.disconnect()
        log.close()


def body(network, node, od, emcys, ck):
    # NMT: boot-up, then the heartbeat says pre-operational.
    try:
        node.nmt.wait_for_bootup(30)
        booted = True
    except Exception as e:  # python-canopen raises NmtError on timeout
        booted = False
        print("master: boot-up: %s" % e)
    ck.check(booted, "boot-up message of node %d" % NODE)
    hb = node.nmt.wait_for_heartbeat(HEARTBEAT_WAIT_S)
    ck.check(hb == "PRE-OPERATIONAL", "heartbeat state after boot-up: %s" % hb)

    # SDO reads.
    sw = node.sdo[0x6041].raw
    ck.check(sw & 0x4F == 0x40, "SDO 0x6041 statusword 0x%04X: switch on disabled" % sw)
    pos = node.sdo[0x6064].raw
    ck.check(isinstance(pos, int) and -2 ** 31 <= pos < 2 ** 31, "SDO 0x6064 position actual %d increments" % pos)
    rated = node.sdo[0x6076].raw
    ck.check(rated == od[0x6076].default, "SDO 0x6076 rated torque %d mNm (EDS default %d)" % (rated, od[0x6076].default))
    ck.check(node.sdo[0x1000].raw == od[0x1000].default, "SDO 0x1000 device type 0x%08X" % od[0x1000].default)
    # A segmented download, python-canopen's choice with force_segment.
    node.sdo.download(0x6071, 0, (-321).to_bytes(2, "little", signed=True), force_segment=True)
    v = node.sdo[0x6071].raw
    node.sdo[0x6071].raw = 0
    ck.check(v == -321, "segmented SDO download of 0x6071 reads back %d" % v)

    # PDO configuration read back by SDO, as p402 does it.
    node.setup_402_state_machine()
    t1, t2, r1 = node.tpdo[1], node.tpdo[2], node.rpdo[1]
    ck.check((t1.cob_id, t1.trans_type, [v.index for v in t1.map]) == (0x180 + NODE, 1, [0x6041, 0x6064]),
             "TPDO1 read by SDO: 0x%X type %s %s" % (t1.cob_id, t1.trans_type, [hex(v.index) for v in t1.map]))
    ck.check((t2.cob_id, t2.trans_type, [v.index for v in t2.map]) == (0x280 + NODE, 4, [0x606C, 0x6077]),
             "TPDO2 read by SDO: 0x%X type %s %s" % (t2.cob_id, t2.trans_type, [hex(v.index) for v in t2.map]))
    ck.check((r1.cob_id, r1.trans_type, [v.index for v in r1.map]) == (0x200 + NODE, 1, [0x6040, 0x6071]),
             "RPDO1 read by SDO: 0x%X type %s %s" % (r1.cob_id, r1.trans_type, [hex(v.index) for v in r1.map]))
    ck.check(0x6041 in node.tpdo_pointers and 0x6040 in node.rpdo_pointers,
             "p402 found the statusword in a TPDO and the controlword in an RPDO")

    # Operational: SYNC producer, RPDO1 every SYNC period.
    node.rpdo[1]["Controlword"].raw = 0
    node.rpdo[1]["Target torque"].raw = 0
    node.rpdo[1].start(SYNC_S)
    node.nmt.state = "OPERATIONAL"
    ck.check(wait_for(lambda: node.nmt.wait_for_heartbeat(HEARTBEAT_WAIT_S) == "OPERATIONAL", 2 * HEARTBEAT_WAIT_S),
             "NMT start: heartbeat says OPERATIONAL")
    # Before any SYNC: a TPDO that allows RTR must answer a remote request.
    for pdo in (t1, t2):
        if pdo.rtr_allowed:
            pdo.remote_request()
            ck.check(pdo.wait_for_reception(5) is not None, "%s allows RTR and answers a remote request" % pdo.name)
        else:
            ck.check(True, "%s declares no RTR allowed (COB-ID bit 30)" % pdo.name)
    network.sync.start(SYNC_S)
    got = t1.wait_for_reception(5) is not None and t2.wait_for_reception(5) is not None
    ck.check(got, "TPDO1 and TPDO2 received on SYNC")

    node.op_mode = "CYCLIC SYNCHRONOUS TORQUE"
    ck.check(node.op_mode == "CYCLIC SYNCHRONOUS TORQUE", "op_mode: %s" % node.op_mode)
    try:
        node.state = "OPERATION ENABLED"
    except RuntimeError as e:
        print("master: enable: %s (state %s, statusword 0x%04X)" % (e, node.state, node.statusword))
    ck.check(node.state == "OPERATION ENABLED", "p402 enable: state %s, statusword 0x%04X"
             % (node.state, node.statusword))

    # CST set-points: torque actual (TPDO2, every 4th SYNC) follows.
    for sp in SETPOINTS:
        node.rpdo[1]["Target torque"].raw = sp
        seen = []

        def follows():
            t2.wait_for_reception(5)
            seen.append(tpdo_value(node, 0x6077))
            return len(seen) >= 2 and abs(seen[-1] - sp) <= 2
        ok = wait_for(follows, 10)
        ck.check(ok and node.state == "OPERATION ENABLED",
                 "set-point %d per mille: torque actual %s, state %s" % (sp, seen[-3:], node.state))

    quick_stop(node, t2, ck)

    # RPDO loss: EMCY 0x8250 and FAULT; python-canopen resets the fault.
    node.rpdo[1].stop()
    ok = wait_for(lambda: 0x8250 in emcys, 10)
    t1.wait_for_reception(5)
    ck.check(ok and node.is_faulted(), "RPDO1 stopped: EMCY %s, state %s" % ([hex(c) for c in emcys], node.state))
    err = node.sdo[0x603F].raw
    ck.check(err == 0x8250, "SDO 0x603F error code 0x%04X" % err)
    node.rpdo[1]["Target torque"].raw = 0
    node.rpdo[1].start(SYNC_S)
    try:
        node.reset_from_fault()
    except RuntimeError as e:
        print("master: reset_from_fault: %s" % e)
    ck.check(node.state == "OPERATION ENABLED" and 0x0000 in emcys,
             "reset_from_fault(): state %s, EMCYs %s" % (node.state, [hex(c) for c in emcys]))

    # Disable and stop.
    try:
        node.state = "SWITCH ON DISABLED"
    except RuntimeError as e:
        print("master: disable: %s" % e)
    ck.check(node.state == "SWITCH ON DISABLED", "disable: state %s" % node.state)
    node.nmt.state = "STOPPED"
    ck.check(wait_for(lambda: node.nmt.wait_for_heartbeat(HEARTBEAT_WAIT_S) == "STOPPED", 2 * HEARTBEAT_WAIT_S), "NMT stop: heartbeat says STOPPED")


def quick_stop(node, t2, ck):
    """Quick stop as a CANopen tool sees it: p402's state setter waits for QUICK STOP ACTIVE in the
    statusword, which the drive keeps for its torque ramp (0x6087)."""
    cob = node.sdo[0x1014].raw
    ck.check(cob == 0x80 + NODE, "SDO 0x1014 COB-ID EMCY 0x%X" % cob)
    node.rpdo[1]["Target torque"].raw = QS_SETPOINT
    ok = wait_for(lambda: t2.wait_for_reception(5) is not None and
                  abs(tpdo_value(node, 0x6077) - QS_SETPOINT) <= 2, 10)
    node.sdo[0x6087].raw = QS_SLOPE
    slope = node.sdo[0x6087].raw
    ck.check(ok and slope == QS_SLOPE, "torque %s per mille before the quick stop, SDO 0x6087 = %d per mille/s"
             % (tpdo_value(node, 0x6077), slope))
    try:
        node.state = "QUICK STOP ACTIVE"
    except RuntimeError as e:
        print("master: quick stop: %s (state %s, statusword 0x%04X)" % (e, node.state, node.statusword))
    ck.check(node.state == "QUICK STOP ACTIVE", "p402 quick stop: state %s, statusword 0x%04X"
             % (node.state, node.statusword))
    # the ramp as the TPDOs show it: quick stop active SYNC after SYNC, the torque actual falling
    qsa, ramp, end = 0, [], time.monotonic() + 30
    while node.state == "QUICK STOP ACTIVE" and time.monotonic() < end:
        if t2.wait_for_reception(5) is not None and node.state == "QUICK STOP ACTIVE":
            ramp.append(tpdo_value(node, 0x6077))
        qsa += 1
    inside = [v for v in ramp if 0 < v < QS_SETPOINT]
    ck.check(qsa >= 2 and len(inside) >= 1 and ramp == sorted(ramp, reverse=True),
             "quick stop active for %d TPDO2 periods, torque actual %s on the way down" % (qsa, ramp[:6]))
    ended = wait_for(lambda: node.state == "SWITCH ON DISABLED", 10)
    torque = node.sdo[0x6077].raw
    ck.check(ended and torque == 0, "the ramp ended in %s by the drive itself, torque actual %d" % (node.state, torque))
    node.rpdo[1]["Target torque"].raw = 0
    try:
        node.state = "OPERATION ENABLED"
    except RuntimeError as e:
        print("master: enable after quick stop: %s" % e)
    ck.check(node.state == "OPERATION ENABLED", "p402 enable after the quick stop: state %s" % node.state)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bus", default="vcan0")
    ap.add_argument("--eds", required=True)
    ap.add_argument("--plant", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    ck = Checks()
    t0 = time.monotonic()
    try:
        run(args, ck)
    except (canopen.SdoAbortedError, canopen.SdoCommunicationError, can.CanError, RuntimeError, ValueError,
            AssertionError) as e:
        ck.check(False, "python-canopen raised %s: %s" % (type(e).__name__, e))
    print("master: %d checks ok, %d failed, %.1f s" % (ck.n_ok, len(ck.failed), time.monotonic() - t0))
    return 1 if ck.failed else 0


if __name__ == "__main__":
    sys.exit(main())
