#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets other than lcm and pil_wire
(those come from tests/fuzz/gen_seeds.c), in each harness's input format:

  scenario      every scenario of scenarios/, as lindy-run reads it
  conf_camera   the calibration file lindy-run writes for the quattro, and
                one with a rotated camera
  can_loopback  the frames of a boot and a 2 ms cycle (NMT, SYNC, boot-up,
                heartbeat, SDO set-up and its answers, RPDO1, TPDO1/2, EMCY)
                as 28-byte loopback datagrams from another node, plus the
                same frames in cansend notation
  co_master,    short programs of the harnesses' operations from every
  drive402      phase snapshot (fuzz_bus.h): cycles with torque, the SDO
                set-up's objects, a foreign NMT, an EMCY, a quick stop
  plant_cli     lindy-plant command lines, one argument per line

    gen_corpus.py DIR   (make fuzz-seeds: DIR = tests/fuzz/corpus)
"""
import glob
import os
import struct
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CAMERA = """; the camera lindy-ctl believes in: quattro's, with calib_rot_deg = 0, calib_pos_m = 0, seed 1
[camera]
width_px = 1024
height_px = 1024
fx = 512
fy = 512
cx = 511.5
cy = 511.5
k1 = -0.050000000000000003
k2 = 0.01
pos_m = 0 0 -0.02
rot_row1 = 1 0 0
rot_row2 = 0 -1 0
rot_row3 = 0 0 -1
"""

# Frames of one boot and one cycle of four drives, as (id, data bytes); ids as the master
# (hal/canopen/co_master.h) and the drives (sim/drive/drive402.h) send them.
FRAMES = [
    (0x000, b"\x82\x00"),                              # NMT reset communication, all nodes
    (0x701, b"\x00"),                                  # boot-up of node 1
    (0x601, b"\x2f\x60\x60\x00\x0a\x00\x00\x00"),      # SDO write 0x6060 = 10 (cst)
    (0x581, b"\x60\x60\x60\x00\x00\x00\x00\x00"),      # its answer
    (0x601, b"\x40\x76\x60\x00\x00\x00\x00\x00"),      # SDO read 0x6076 rated torque
    (0x581, b"\x43\x76\x60\x00\xd0\x07\x00\x00"),      # 2000 mNm
    (0x601, b"\x40\x01\x18\x02\x00\x00\x00\x00"),      # SDO read 0x1801:02
    (0x581, b"\x4f\x01\x18\x02\x04\x00\x00\x00"),      # every 4th SYNC
    (0x601, b"\x2b\x17\x10\x00\x64\x00\x00\x00"),      # 0x1017 = 100 ms
    (0x601, b"\x2b\x00\x14\x05\x08\x00\x00\x00"),      # 0x1400:05 = 8 ms
    (0x581, b"\x80\x00\x14\x05\x11\x00\x09\x06"),      # abort: sub-index does not exist
    (0x000, b"\x01\x00"),                              # NMT start, all nodes
    (0x080, b""),                                      # SYNC
    (0x181, b"\x21\x06\x00\x10\x00\x00"),              # TPDO1 statusword + position
    (0x281, b"\x10\x00\x00\x00\x64\x00"),              # TPDO2 velocity + torque
    (0x201, b"\x0f\x00\xf4\x01"),                      # RPDO1 enable operation, 500 per mille
    (0x201, b"\x06\x00\x00\x00"),                      # RPDO1 shutdown
    (0x701, b"\x05"),                                  # heartbeat, operational
    (0x081, b"\x50\x82\x11\x00\x00\x00\x00\x00"),      # EMCY 0x8250 RPDO timeout
    (0x081, b"\x00\x00\x00\x00\x00\x00\x00\x00"),      # EMCY error reset
    (0x202, b"\x0f\x00\xff\x7f"),                      # a foreign full-torque RPDO1
    (0x12345678 | 0x80000000, b"\x01\x02"),            # an extended frame
    (0x123 | 0x40000000, b""),                         # a remote request
]


def write(d, name, data):
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def dgram(can_id, data, sender=b"\x01\x02\x03\x04\x05\x06\x07\x08"):
    """hal/can.h loopback layout: magic, version, sender, id, dlc, reserved, data."""
    dlc = 0 if can_id & 0x40000000 else len(data)
    return b"LCF\x01" + sender + struct.pack("<IB3x", can_id, dlc) + data.ljust(8, b"\x00")


def cansend(can_id, data):
    if can_id & 0x40000000:
        return "%03X#R" % (can_id & 0x7FF)
    ident = "%08X" % (can_id & 0x1FFFFFFF) if can_id & 0x80000000 else "%03X" % can_id
    return ident + "#" + data.hex().upper()


def can_seeds(out):
    d = os.path.join(out, "can_loopback")
    for k, (i, data) in enumerate(FRAMES):
        write(d, "dgram-%02d" % k, b"\x00" + dgram(i, data))
        write(d, "text-%02d" % k, b"\x03" + cansend(i, data).encode())
    write(d, "dgram-own", b"\x00" + dgram(0x080, b"", sender=bytes.fromhex("1032547698badcfe")))
    write(d, "dgram-truncated", b"\x02" + dgram(0x181, b"\x21\x06"))


# fuzz_co_master.c / fuzz_drive402.c operations: (op byte, argument bytes)
def frame_op(op, can_id, data, raw=True):
    """A raw frame: how (odd) | id u16 | dlc | 8 data bytes, then the arrival offset byte."""
    return bytes([op, 1]) + struct.pack("<HB", can_id, len(data)) + data.ljust(8, b"\x00") + b"\x05"


def master_seeds(out):
    d = os.path.join(out, "co_master")
    cycle = bytes([3]) + b"\x05\x88\x13" * 4          # a cycle with 5 Nm on each joint
    for snap in range(8):
        write(d, "snap%d-cycles" % snap, bytes([snap, 0]) + cycle * 4)
        prog = bytes([snap, 0]) + cycle
        for i, data in FRAMES:
            if i <= 0x7FF:
                prog += frame_op(0, i, data)
        write(d, "snap%d-frames" % snap, prog + cycle)
    write(d, "run-quickstop", bytes([4, 0]) + cycle + bytes([5, 1]) + cycle * 6)
    write(d, "run-mute-node2", bytes([4, 2]) + cycle * 8 + bytes([6]) + struct.pack("<HB", 60000, 1))
    write(d, "run-nan-torque", bytes([4, 0]) + bytes([4, 1, 0, 0, 0]) + cycle)


def drive_seeds(out):
    d = os.path.join(out, "drive402")
    for snap in range(8):
        prog = bytes([snap, 0])
        for i, data in FRAMES:
            if i <= 0x7FF:
                prog += frame_op(0, i, data) + bytes([3, 5, 0x10, 0, 5, 0, 0, 0xd0, 0x07, 8])
        write(d, "snap%d-frames" % snap, prog + bytes([6]) * 3)
    # SDO segmented download initiate + segment, and a read of each set-up object
    seg = frame_op(0, 0x601, b"\x21\x87\x60\x00\x04\x00\x00\x00") + frame_op(0, 0x601, b"\x00\x10\x27\x00\x00\x00\x00\x00")
    write(d, "sdo-segmented", bytes([2, 0]) + seg + bytes([3, 5, 0, 0, 5, 0, 0, 0, 1, 8]))
    write(d, "run-fault", bytes([4, 0, 6, 5, 0x10, 0x23, 6, 6]))


def plant_cli_seeds(out):
    d = os.path.join(out, "plant_cli")
    lines = [
        "--config\nscenarios/demo-circle.ini\n--mode\nlockstep\n--source\ncan",
        "--robot\nquattro\n--duration\n2.5\n--seed\n7\n--mass-frac\n0.1\n--geometry-m\n0.001",
        "--source\nplayback\n--traj\ncircle\n--camera\non\n-q",
        "--lcm-url\nudpm://239.255.76.67:7667?ttl=0\n--ack-timeout\n5\n--can-bus\nloopback",
        "--rt-prio\n0\n--cpu\n1\n--log\n/tmp/lindy-fuzz-plant.log",
        "--help",
        "-c\nscenarios/fault-can_drop.ini",
        "--robot\ngough_stewart\n--source\nplayback\n--traj\ncircle\n--duration\n0.5\n--camera\non",
    ]
    for k, s in enumerate(lines):
        write(d, "argv-%d" % k, s.encode())


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "tests/fuzz/corpus")
    for p in sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.ini"))):
        with open(p, "rb") as f:
            write(os.path.join(out, "scenario"), os.path.basename(p), f.read())
    write(os.path.join(out, "conf_camera"), "quattro.ini", CAMERA.encode())
    rotated = CAMERA.replace("rot_row1 = 1 0 0", "rot_row1 = 0 1 0").replace("rot_row2 = 0 -1 0", "rot_row2 = 1 0 0")
    write(os.path.join(out, "conf_camera"), "rotated.ini", rotated.encode())
    can_seeds(out)
    master_seeds(out)
    drive_seeds(out)
    plant_cli_seeds(out)


if __name__ == "__main__":
    main()
