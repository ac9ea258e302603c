"""Unit tests of lindy_can without a plant: the datagram codec, the bus spec,
python-can message conversion, and a LindyBus on a private group fed with
bad datagrams from a plain UDP socket.

The codec is also checked against the C side's own decoder: hal/can*.c is
compiled into a shared library and lindy_can_loopback_decode() must give
the same result as wire.decode() for every datagram of a seeded set (valid
frames, mutations of them, random bytes).

Usage: python -m unittest discover -s python/lindy_can/tests -v   (from the repository root)
"""
import ctypes
import glob
import os
import random
import socket
import struct
import subprocess
import tempfile
import time
import unittest

import can

from lindy_can import ChannelError, LindyBus
from lindy_can import wire
from lindy_can.bus import frame_to_message, message_to_frame

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
SENDER = bytes(range(1, 9))
OTHER = b"\xa0\xa1\xa2\xa3\xa4\xa5\xa6\xa7"
# A private port per run, so parallel runs and the plant's default bus stay apart.
PORT = 20000 + (os.getpid() * 7 + 3) % 30000
GROUP = "239.255.76.69"


def dgram(can_id, dlc, data=b"", sender=OTHER, magic=b"LCF", version=1, reserved=b"\0\0\0"):
    """A datagram written field by field from hal/can.h's table, independent of wire.encode()."""
    return magic + bytes([version]) + sender + struct.pack("<I", can_id) + bytes([dlc]) + reserved + \
        bytes(data).ljust(8, b"\0")


class Codec(unittest.TestCase):
    FRAMES = [  # can_id with flags, dlc, data
        (0x123, 2, b"\xde\xad"),
        (0x000, 0, b""),
        (0x7FF, 8, bytes(range(8))),
        (wire.EFF_FLAG | 0x1ABCDEF0, 8, b"\x11\x22\x33\x44\x55\x66\x77\x88"),
        (wire.EFF_FLAG | 0x0, 1, b"\x01"),
        (wire.RTR_FLAG | 0x701, 1, b""),
        (wire.EFF_FLAG | wire.RTR_FLAG | 0x1FFFFFFF, 8, b""),
        (wire.ERR_FLAG | 0x04, 8, b"\0\x10\0\0\0\0\0\0"),
    ]

    def test_layout(self):
        d = wire.encode(SENDER, wire.EFF_FLAG | 0x01020304, 3, b"\xaa\xbb\xcc")
        self.assertEqual(d.hex(), "4c434601" "0102030405060708" "04030281" "03" "000000" "aabbcc0000000000")
        self.assertEqual(len(d), wire.DGRAM_SIZE)

    def test_round_trip(self):
        for can_id, dlc, data in self.FRAMES:
            with self.subTest(can_id=hex(can_id)):
                d = wire.encode(SENDER, can_id, dlc, data)
                self.assertEqual(d, dgram(can_id, dlc, data, sender=SENDER))
                self.assertEqual(wire.decode(OTHER, d), (wire.OK, (can_id, dlc, data, SENDER)))
                self.assertEqual(wire.decode(SENDER, d), (wire.OWN, (can_id, dlc, data, SENDER)))

    def test_rtr_sends_no_data(self):
        d = wire.encode(SENDER, wire.RTR_FLAG | 0x181, 4, b"")
        self.assertEqual(d[20:], bytes(8))
        self.assertEqual(wire.decode(OTHER, d)[1][:3], (wire.RTR_FLAG | 0x181, 4, b""))

    def test_ignored_fields(self):
        # reserved bytes and data past dlc are ignored on receive
        d = dgram(0x200, 2, b"\x01\x02\xff\xff\xff\xff\xff\xff", reserved=b"\xff\xff\xff")
        self.assertEqual(wire.decode(SENDER, d), (wire.OK, (0x200, 2, b"\x01\x02", OTHER)))
        d = dgram(wire.RTR_FLAG | 0x200, 2, b"\x01\x02")
        self.assertEqual(wire.decode(SENDER, d)[1][2], b"")

    def test_bad_datagrams(self):
        good = dgram(0x123, 1, b"\x01")
        cases = [
            (good[:-1], wire.BAD_SIZE), (good + b"\0", wire.BAD_SIZE), (b"", wire.BAD_SIZE),
            (b"LCF", wire.BAD_SIZE), (bytes(100), wire.BAD_SIZE),
            (dgram(0x123, 1, magic=b"LCG"), wire.BAD_HEADER), (dgram(0x123, 1, magic=b"lcf"), wire.BAD_HEADER),
            (dgram(0x123, 1, version=0), wire.BAD_HEADER), (dgram(0x123, 1, version=2), wire.BAD_HEADER),
            (dgram(0x123, 9), wire.BAD_FRAME), (dgram(0x123, 255), wire.BAD_FRAME),
            (dgram(0x800, 0), wire.BAD_FRAME),                                  # 12 bits without EFF
            (dgram(0x10000000 | 0x123, 0), wire.BAD_FRAME),                     # id bit 28 without EFF
            (dgram(wire.ERR_FLAG | wire.RTR_FLAG | 4, 8), wire.BAD_FRAME),      # RTR on an error frame
            (dgram(wire.ERR_FLAG | wire.EFF_FLAG | 4, 8), wire.BAD_FRAME),      # EFF on an error frame
        ]
        for d, want in cases:
            with self.subTest(d=d.hex()):
                self.assertEqual(wire.decode(SENDER, d), (want, None))
        self.assertEqual(wire.decode(SENDER, good, truncated=True), (wire.BAD_SIZE, None))
        # the node's own frame is recognised before the frame check, as in C
        self.assertEqual(wire.decode(OTHER, dgram(0x123, 9)), (wire.OWN, None))

    def test_encode_refuses(self):
        for can_id, dlc, data in [(0x800, 0, b""), (0x123, 9, bytes(9)), (0x123, 2, b"\x01"),
                                  (wire.ERR_FLAG | wire.RTR_FLAG | 1, 0, b""), (1 << 32, 0, b"")]:
            with self.subTest(can_id=hex(can_id), dlc=dlc):
                with self.assertRaises(ValueError):
                    wire.encode(SENDER, can_id, dlc, data)


class AgainstC(unittest.TestCase):
    """wire.decode() and the C side's lindy_can_loopback_decode() on the same datagrams."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        so = os.path.join(cls.tmp.name, "lindy_can_c.so")
        srcs = sorted(glob.glob(os.path.join(ROOT, "hal", "can*.c")))
        r = subprocess.run(["cc", "-std=c11", "-O1", "-shared", "-fPIC", "-I" + os.path.join(ROOT, "hal"), "-o", so]
                           + srcs, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError("cc of %s failed: %s" % (srcs, r.stderr))
        cls.lib = ctypes.CDLL(so)
        cls.lib.lindy_can_loopback_decode.restype = ctypes.c_int

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    class Frame(ctypes.Structure):  # lindy_can_frame_t
        _fields_ = [("id", ctypes.c_uint32), ("dlc", ctypes.c_uint8), ("data", ctypes.c_uint8 * 8),
                    ("t_us", ctypes.c_int64)]

    def c_decode(self, own, d, truncated):
        f = self.Frame()
        buf = (ctypes.c_uint8 * max(len(d), 1)).from_buffer_copy(d or b"\0")
        r = self.lib.lindy_can_loopback_decode((ctypes.c_uint8 * 8).from_buffer_copy(own), buf,
                                               ctypes.c_size_t(len(d)), int(truncated), ctypes.byref(f))
        return r, f

    def datagrams(self, rng):
        ids = [0, 0x7FF, 0x800, 0x1FFFFFFF, 0x20000000, wire.EFF_FLAG | 0x1FFFFFFF, wire.RTR_FLAG | 0x7FF,
               wire.ERR_FLAG | 0x1FFFFFFF, wire.ERR_FLAG | wire.RTR_FLAG, wire.EFF_FLAG | wire.ERR_FLAG, 0xFFFFFFFF]
        for _ in range(3000):
            kind = rng.randrange(4)
            can_id = rng.choice(ids) if kind == 0 else rng.getrandbits(32) & rng.choice(
                [0x7FF, 0x1FFFFFFF, 0xFFFFFFFF, 0xE00007FF, 0xC0000FFF])
            dlc = rng.choice([0, 1, 7, 8, 9, 15, 255]) if kind < 2 else rng.randrange(10)
            d = bytearray(dgram(can_id, dlc, bytes(rng.getrandbits(8) for _ in range(8)),
                                sender=rng.choice([SENDER, OTHER])))
            if kind == 2:  # one byte changed anywhere
                d[rng.randrange(len(d))] = rng.getrandbits(8)
            elif kind == 3:  # random length and bytes
                d = bytearray(rng.getrandbits(8) for _ in range(rng.choice([0, 1, 27, 28, 29])))
            yield bytes(d), rng.random() < 0.02

    def test_same_result(self):
        rng = random.Random(21)
        seen = set()
        for d, trunc in self.datagrams(rng):
            r_c, f = self.c_decode(SENDER, d, trunc)
            r_py, frame = wire.decode(SENDER, d, trunc)
            seen.add(r_py)
            self.assertEqual(r_py, r_c, "datagram %s truncated %s" % (d.hex(), trunc))
            if r_c == 0:
                can_id, dlc, data, _ = frame
                c_data = b"" if f.id & wire.RTR_FLAG else bytes(f.data)[:f.dlc]
                self.assertEqual((can_id, dlc, data), (f.id, f.dlc, c_data), d.hex())
        self.assertEqual(seen, {wire.OK, wire.OWN, wire.BAD_SIZE, wire.BAD_HEADER, wire.BAD_FRAME})


class Channel(unittest.TestCase):
    def test_good(self):
        self.assertEqual(wire.parse_channel("loopback"), ("239.255.76.69", 7670, "loopback:239.255.76.69:7670"))
        self.assertEqual(wire.parse_channel("loopback:239.1.2.3:1"), ("239.1.2.3", 1, "loopback:239.1.2.3:1"))
        self.assertEqual(wire.parse_channel("loopback:224.0.0.1:65535")[1], 65535)
        self.assertEqual(wire.parse_channel("loopback:239.1.2.3:+80")[1], 80)  # as strtoul reads it

    def test_bad(self):
        # hal/can.c's list (tests/hal/test_can.c) and a few more
        for spec in ["", "can0", "loopbackX", "loopback:", "loopback:7670", "loopback:10.0.0.1:7670",
                     "loopback:239.1.1.1:0", "loopback:239.1.1.1:70000", "loopback:239.1.1.1:12x",
                     "loopback:nonsense:7670", "socketcan:vcan0", "auto", "loopback:239.1.1.1:",
                     "loopback::7670", "loopback:239.1.1.1:-1", "loopback:239.01.1.1:7670",
                     "loopback:240.0.0.0:7670", "loopback:239.1.1.1:99999999999999999999", None, 7670]:
            with self.subTest(spec=spec):
                with self.assertRaises(ValueError):
                    wire.parse_channel(spec)
                with self.assertRaises(can.CanInitializationError):
                    LindyBus(channel=spec)


class Messages(unittest.TestCase):
    def test_round_trip(self):
        msgs = [can.Message(arbitration_id=0x123, data=b"\x01\x02", is_extended_id=False),
                can.Message(arbitration_id=0x1ABCDEF0, data=bytes(8), is_extended_id=True),
                can.Message(arbitration_id=0x7FF, is_remote_frame=True, dlc=4, is_extended_id=False),
                can.Message(arbitration_id=0x1FFFFFFF, is_remote_frame=True, dlc=0, is_extended_id=True),
                can.Message(arbitration_id=0x04, is_error_frame=True, data=bytes(8), is_extended_id=False)]
        for m in msgs:
            with self.subTest(m=str(m)):
                can_id, dlc, data = message_to_frame(m)
                back = frame_to_message(can_id, dlc, data, 1.5)
                self.assertTrue(back.equals(m, timestamp_delta=None), "%s -> %s" % (m, back))

    def test_flags(self):
        self.assertEqual(message_to_frame(can.Message(arbitration_id=0x181, is_extended_id=False,
                                                      is_remote_frame=True, dlc=2))[0], wire.RTR_FLAG | 0x181)
        self.assertEqual(message_to_frame(can.Message(arbitration_id=0x181, data=b""))[0], wire.EFF_FLAG | 0x181)
        # error frames carry class bits only, whatever is_extended_id says
        self.assertEqual(message_to_frame(can.Message(arbitration_id=0x04, is_error_frame=True, data=bytes(8)))[0],
                         wire.ERR_FLAG | 0x04)

    def test_refused(self):
        for m in [can.Message(arbitration_id=0x800, is_extended_id=False),
                  can.Message(arbitration_id=0x20000000, is_extended_id=True),
                  can.Message(arbitration_id=0x123, is_extended_id=False, is_fd=True, data=bytes(12)),
                  can.Message(arbitration_id=0x123, is_extended_id=False, data=bytes(8), dlc=9),
                  can.Message(arbitration_id=0x4, is_error_frame=True, is_remote_frame=True)]:
            with self.subTest(m=repr(m)):
                with self.assertRaises(ValueError):
                    message_to_frame(m)


class OnTheBus(unittest.TestCase):
    """Two LindyBus nodes and a raw UDP socket on a private group and port."""

    def setUp(self):
        self.channel = "loopback:%s:%d" % (GROUP, PORT)
        self.a = can.Bus(interface="lindy", channel=self.channel)
        self.b = can.Bus(interface="lindy", channel=self.channel)
        self.raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.raw.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
        self.raw.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)

    def tearDown(self):
        self.a.shutdown()
        self.b.shutdown()
        self.raw.close()

    def test_interface_registered(self):
        self.assertIsInstance(self.a, LindyBus)
        self.assertEqual(self.a.channel_info, "lindy " + self.channel)

    def test_send_receive(self):
        t0 = time.time()
        self.a.send(can.Message(arbitration_id=0x181, data=b"\x01\x02\x03", is_extended_id=False))
        m = self.b.recv(2)
        t1 = time.time()
        self.assertIsNotNone(m)
        self.assertEqual((m.arbitration_id, m.is_extended_id, bytes(m.data), m.is_rx), (0x181, False, b"\x01\x02\x03", True))
        self.assertEqual(m.channel, self.channel)
        self.assertTrue(t0 - 0.01 <= m.timestamp <= t1 + 0.01, (t0, m.timestamp, t1))
        self.assertIsNone(self.a.recv(0.1))  # its own frame is dropped ...
        self.assertEqual((self.a.stats.tx, self.a.stats.rx_own, self.b.stats.rx), (1, 1, 1))

    def test_receive_own(self):
        c = LindyBus(channel=self.channel, receive_own_messages=True)
        try:
            c.send(can.Message(arbitration_id=0x77F, data=b"\x05", is_extended_id=False))
            m = c.recv(2)
            self.assertIsNotNone(m)
            self.assertEqual((m.arbitration_id, m.is_rx), (0x77F, False))  # ... or given back as sent
            m = self.a.recv(2)
            self.assertEqual((m.arbitration_id, m.is_rx), (0x77F, True))
        finally:
            c.shutdown()

    def test_bad_datagrams_counted(self):
        bad = [dgram(0x123, 1)[:-1], dgram(0x123, 1) + b"\0", b"",            # size
               dgram(0x123, 1, magic=b"XCF"), dgram(0x123, 1, version=7),     # header
               dgram(0x123, 9), dgram(0x800, 0), dgram(wire.ERR_FLAG | wire.RTR_FLAG, 0)]  # frame
        for d in bad:
            self.raw.sendto(d, (GROUP, PORT))
        self.raw.sendto(dgram(0x2AA, 2, b"\x0a\x0b"), (GROUP, PORT))
        m = self.b.recv(2)  # the bad ones are skipped without an exception
        self.assertIsNotNone(m)
        self.assertEqual((m.arbitration_id, bytes(m.data)), (0x2AA, b"\x0a\x0b"))
        st = self.b.stats
        self.assertEqual((st.rx_bad_size, st.rx_bad_header, st.rx_bad_frame, st.rx_malformed, st.rx),
                         (3, 2, 3, 8, 1))
        # nothing but bad datagrams: recv times out with None
        for d in bad:
            self.raw.sendto(d, (GROUP, PORT))
        self.assertIsNone(self.b.recv(0.3))
        self.assertEqual(self.b.stats.rx_malformed, 16)

    def test_filters(self):
        self.b.set_filters([{"can_id": 0x700, "can_mask": 0x780, "extended": False}])
        self.a.send(can.Message(arbitration_id=0x181, data=b"\x01", is_extended_id=False))
        self.a.send(can.Message(arbitration_id=0x701, data=b"\x05", is_extended_id=False))
        m = self.b.recv(2)
        self.assertEqual(m.arbitration_id, 0x701)

    def test_send_refused(self):
        with self.assertRaises(ValueError):
            self.a.send(can.Message(arbitration_id=0x800, is_extended_id=False))
        self.assertEqual(self.a.stats.tx, 0)

    def test_fd_refused(self):
        with self.assertRaises(can.CanInterfaceNotImplementedError):
            LindyBus(channel=self.channel, fd=True)

    def test_fileno(self):
        self.a.send(can.Message(arbitration_id=0x100, data=b"", is_extended_id=False))
        import select
        r, _, _ = select.select([self.b.fileno()], [], [], 2)
        self.assertEqual(r, [self.b.fileno()])


if __name__ == "__main__":
    unittest.main()
