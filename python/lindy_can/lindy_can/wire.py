"""The loopback bus's wire format and bus spec, as hal/can.h and hal/can_loopback.c define them.

One classic CAN frame per UDP datagram, 28 bytes:

    offset size  field
         0    3  magic "LCF" (0x4C 0x43 0x46)
         3    1  version, 1
         4    8  sender id: random per open, so a node drops its own frames
        12    4  can_id, u32 little-endian, bit 31 EFF, bit 30 RTR, bit 29 ERR
        16    1  dlc, 0..8
        17    3  reserved: 0 on send, ignored on receive
        20    8  data: bytes past dlc 0 on send, ignored on receive

Pure functions without sockets, so the codec can be tested against the C
side's rules without a bus.
"""
import ipaddress
import re
import struct

MAGIC = b"LCF"
VERSION = 1
DGRAM_SIZE = 28

EFF_FLAG = 0x80000000  # 29-bit extended frame format
RTR_FLAG = 0x40000000  # remote transmission request
ERR_FLAG = 0x20000000  # error frame (class bits in the id)
SFF_MASK = 0x000007FF
EFF_MASK = 0x1FFFFFFF
ERR_MASK = 0x1FFFFFFF
MAX_DLC = 8

DEFAULT_GROUP = "239.255.76.69"
DEFAULT_PORT = 7670

# lindy_can_loopback_decode()'s results: 0 a frame, 1 the node's own frame,
# negative a malformed datagram by reason.
OK = 0
OWN = 1
BAD_SIZE = -1    # wrong size or truncated
BAD_HEADER = -2  # another magic or version
BAD_FRAME = -3   # dlc > 8, or id and flags that frame_check() refuses

_HEADER = struct.Struct("<3sB8sIB3x8s")
assert _HEADER.size == DGRAM_SIZE


class ChannelError(ValueError):
    """A bus spec that is not "loopback" or "loopback:GROUP:PORT"."""


def frame_check(can_id, dlc):
    """True when id, flags and dlc form a frame lindy_can_frame_check() accepts.

    Error frames carry only class bits (no EFF, no RTR); an extended id takes
    29 bits, a standard one 11, both may have RTR."""
    if not 0 <= dlc <= MAX_DLC or not 0 <= can_id <= 0xFFFFFFFF:
        return False
    if can_id & ERR_FLAG:
        allowed = ERR_FLAG | ERR_MASK
    elif can_id & EFF_FLAG:
        allowed = EFF_FLAG | RTR_FLAG | EFF_MASK
    else:
        allowed = RTR_FLAG | SFF_MASK
    return can_id & ~allowed == 0


def encode(sender, can_id, dlc, data=b""):
    """The datagram of one frame. can_id carries the flag bits; an RTR frame's
    data is not sent (dlc is the requested length). Raises ValueError for a
    frame the C side would refuse to send."""
    if len(sender) != 8:
        raise ValueError("sender id must be 8 bytes, not %d" % len(sender))
    if not frame_check(can_id, dlc):
        raise ValueError("invalid CAN frame: id 0x%X, dlc %d" % (can_id, dlc))
    payload = b"" if can_id & RTR_FLAG else bytes(data)
    if not can_id & RTR_FLAG and len(payload) != dlc:
        raise ValueError("dlc %d but %d data bytes" % (dlc, len(payload)))
    return _HEADER.pack(MAGIC, VERSION, bytes(sender), can_id, dlc, payload.ljust(8, b"\0"))


def decode(own_sender, datagram, truncated=False):
    """(result, frame) for one received datagram, in lindy_can_loopback_decode()'s
    order of checks: size, header, own sender, frame. frame is (can_id, dlc,
    data, sender) for OK and a valid OWN, None otherwise. Never raises for
    any bytes."""
    if truncated or len(datagram) != DGRAM_SIZE:
        return BAD_SIZE, None
    magic, version, sender, can_id, dlc, data = _HEADER.unpack(datagram)
    if magic != MAGIC or version != VERSION:
        return BAD_HEADER, None
    valid = frame_check(can_id, dlc)
    # the C side drops its own datagrams before the frame check; one that
    # fails it (only a forged one can) stays OWN but carries no frame
    if sender == own_sender:
        return OWN, _frame(can_id, dlc, data, sender) if valid else None
    if not valid:
        return BAD_FRAME, None
    return OK, _frame(can_id, dlc, data, sender)


def _frame(can_id, dlc, data, sender):
    return can_id, dlc, (b"" if can_id & RTR_FLAG else data[:dlc]), sender


# strtoul(..., 10) as lb_parse_arg() calls it: leading C white space and a
# sign, then decimal digits to the end. A minus sign negates, so no port
# written with one lands in 1..65535.
_PORT_RE = re.compile(r"[ \t\n\v\f\r]*([+-]?)([0-9]+)")


def parse_channel(channel):
    """(group, port, name) of a bus spec, with hal/can.c's rules: "loopback"
    takes the defaults, "loopback:GROUP:PORT" splits at the last colon, GROUP
    an IPv4 multicast address, PORT 1..65535. Raises ChannelError with the
    reason otherwise."""
    if not isinstance(channel, str):
        raise ChannelError("channel must be a string such as 'loopback' or 'loopback:%s:%d', not %r"
                           % (DEFAULT_GROUP, DEFAULT_PORT, channel))
    if channel == "loopback":
        arg = ""
    elif channel.startswith("loopback:"):
        arg = channel[len("loopback:"):]
        if arg == "":
            raise ChannelError("'%s': nothing after ':' (loopback:GROUP:PORT)" % channel)
    else:
        hint = " (a SocketCAN interface is python-can's interface='socketcan')" if channel.startswith(
            "socketcan") or channel == "auto" else ""
        raise ChannelError("unknown lindy bus '%s': expected loopback or loopback:GROUP:PORT%s" % (channel, hint))
    group, port = DEFAULT_GROUP, DEFAULT_PORT
    if arg:
        gs, colon, ps = arg.rpartition(":")
        if not colon or not gs or len(gs) >= 16:
            raise ChannelError("loopback:%s: expected loopback:GROUP:PORT (loopback:%s:%d)"
                               % (arg, DEFAULT_GROUP, DEFAULT_PORT))
        m = _PORT_RE.fullmatch(ps)
        if m is None or m.group(1) == "-" or not 1 <= int(m.group(2)) <= 65535:
            raise ChannelError("loopback:%s: port must be 1..65535" % arg)
        group, port = gs, int(m.group(2))
    if not _is_dotted_quad(group) or not ipaddress.IPv4Address(group).is_multicast:
        raise ChannelError("loopback: '%s' is not an IPv4 multicast group (224.0.0.0/4)" % group)
    return group, port, "loopback:%s:%d" % (group, port)


def _is_dotted_quad(s):
    """inet_pton(AF_INET)'s form: four decimal parts 0..255, no leading zeros."""
    parts = s.split(".")
    return len(parts) == 4 and all(
        p.isascii() and p.isdigit() and int(p) <= 255 and (p == "0" or p[0] != "0") for p in parts)
