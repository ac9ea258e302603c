"""python-can bus over lindy's loopback CAN bus (hal/can_loopback.c).

    bus = can.Bus(interface="lindy", channel="loopback:239.255.76.69:7670")

Every bus object is one node, as every lindy_can_open() is: its own UDP
socket bound to GROUP:PORT and joined to the group on lo, ttl 0, multicast
loop on, and a random sender id. The multicast loop returns a node's own
datagrams too; with receive_own_messages=False (the default, and the C
side's only behaviour) they are dropped and counted as rx_own, with True
they come back as messages with is_rx=False, as python-can's socketcan bus
gives them with CAN_RAW_RECV_OWN_MSGS.

Datagrams that are not valid frames are dropped and counted by reason in
bus.stats, as the C side counts them; recv() never raises for one.
Timestamps are the kernel's receive time (SO_TIMESTAMPNS), seconds since
the epoch as python-can's other buses give them.
"""
import errno
import fcntl
import os
import select
import socket
import struct
import time
from dataclasses import dataclass

import can

from . import wire

# Linux values, for Pythons whose socket module lacks the names.
_SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)
_SO_RXQ_OVFL = getattr(socket, "SO_RXQ_OVFL", 40)
_SO_RCVBUFFORCE = getattr(socket, "SO_RCVBUFFORCE", 33)
_SIOCGIFFLAGS = 0x8913
_IFF_UP = 0x1
# LINDY_CAN_RCVBUF_BYTES: a queued 28-byte datagram costs about 830 bytes of
# socket buffer, so the kernel default holds only about 256 frames.
_RCVBUF_BYTES = 4194304
# LINDY_CAN_RECV_SKIP_MAX: datagrams one wait may drop before it gives the
# caller control back, so a flood of bad ones cannot trap it.
_SKIP_MAX = 256
_TIMESPEC = struct.Struct("@ll")  # struct timespec: tv_sec, tv_nsec
_ANC_SPACE = socket.CMSG_SPACE(_TIMESPEC.size) + socket.CMSG_SPACE(4)


class ChannelError(wire.ChannelError, can.CanInitializationError):
    """A bad channel string: both a ValueError and python-can's initialisation error."""

    def __init__(self, message):
        can.CanInitializationError.__init__(self, message)


@dataclass
class LindyBusStats:
    """Counters since open, named as lindy_can_stats_t's."""
    tx: int = 0             # frames sent
    rx: int = 0             # frames received (error frames and own frames delivered included)
    tx_full: int = 0        # sends that found the socket buffer full
    tx_nobufs: int = 0      # sends refused with ENOBUFS
    tx_errors: int = 0      # other send failures
    rx_errors: int = 0      # receive failures other than "nothing pending"
    rx_overflow: int = 0    # datagrams the kernel dropped on a full receive queue (SO_RXQ_OVFL)
    rx_err_frames: int = 0  # error frames received (ERR flag)
    rx_malformed: int = 0   # datagrams dropped as malformed: the sum of the three below
    rx_bad_size: int = 0    # ... of the wrong size or truncated
    rx_bad_header: int = 0  # ... with another magic or version
    rx_bad_frame: int = 0   # ... whose frame lindy_can_frame_check() refuses
    rx_own: int = 0         # own frames dropped (receive_own_messages=False)
    rcvbuf_bytes: int = 0   # kernel receive buffer granted at open
    last_errno: int = 0     # errno of the latest failed send or receive, 0 if none


def message_to_frame(msg):
    """(can_id with flag bits, dlc, data) of a python-can message. Raises
    ValueError for what a classic CAN frame on this bus cannot carry."""
    if msg.is_fd:
        raise ValueError("the lindy loopback bus carries classic CAN frames only, not CAN FD")
    dlc = msg.dlc
    if msg.is_error_frame:
        # class bits only: the C side refuses EFF or RTR beside ERR
        if msg.is_remote_frame or not 0 <= msg.arbitration_id <= wire.ERR_MASK:
            raise ValueError("error frame with RTR or class bits 0x%X past 29 bits" % msg.arbitration_id)
        can_id = wire.ERR_FLAG | msg.arbitration_id
    else:
        mask = wire.EFF_MASK if msg.is_extended_id else wire.SFF_MASK
        if not 0 <= msg.arbitration_id <= mask:
            raise ValueError("arbitration id 0x%X out of range for a %s id"
                             % (msg.arbitration_id, "29-bit" if msg.is_extended_id else "11-bit"))
        can_id = msg.arbitration_id | (wire.EFF_FLAG if msg.is_extended_id else 0)
        if msg.is_remote_frame:
            can_id |= wire.RTR_FLAG
    if not 0 <= dlc <= wire.MAX_DLC:
        raise ValueError("dlc %d: a classic CAN frame has 0..8 bytes" % dlc)
    data = b"" if msg.is_remote_frame else bytes(msg.data)
    if not msg.is_remote_frame and len(data) != dlc:
        raise ValueError("dlc %d but %d data bytes" % (dlc, len(data)))
    return can_id, dlc, data


def frame_to_message(can_id, dlc, data, timestamp, channel=None, is_rx=True):
    """The python-can message of a decoded frame."""
    is_err = bool(can_id & wire.ERR_FLAG)
    is_ext = bool(can_id & wire.EFF_FLAG)
    if is_err:
        arb = can_id & wire.ERR_MASK
    else:
        arb = can_id & (wire.EFF_MASK if is_ext else wire.SFF_MASK)
    return can.Message(timestamp=timestamp, arbitration_id=arb, is_extended_id=is_ext,
                       is_remote_frame=bool(can_id & wire.RTR_FLAG), is_error_frame=is_err,
                       dlc=dlc, data=data, channel=channel, is_rx=is_rx)


class LindyBus(can.BusABC):
    """One node on lindy's loopback CAN bus."""

    def __init__(self, channel="loopback", can_filters=None, receive_own_messages=False, fd=False, **kwargs):
        """channel: "loopback" (239.255.76.69:7670) or "loopback:GROUP:PORT".
        fd must be false: the bus carries classic CAN. Other keyword arguments
        python-can passes to every bus (bitrate, single_handle, ...) have no
        meaning on a bus without a wire and are ignored."""
        try:
            self._group, self._port, self._name = wire.parse_channel(channel)
        except wire.ChannelError as e:
            raise ChannelError(str(e)) from None
        if fd:
            raise can.CanInterfaceNotImplementedError("the lindy loopback bus carries classic CAN frames only, not CAN FD")
        self.channel = self._name
        self.channel_info = "lindy " + self._name
        self.receive_own_messages = bool(receive_own_messages)
        self.stats = LindyBusStats()
        self._sender = os.urandom(8)
        self._sock = self._open_socket()
        self._dest = (self._group, self._port)
        super().__init__(channel=self._name, can_filters=can_filters, **kwargs)

    def _open_socket(self):
        try:
            s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
        except OSError as e:
            raise can.CanInitializationError("loopback: socket(AF_INET, SOCK_DGRAM): %s" % e.strerror,
                                             error_code=e.errno) from None
        step = ["socket"]
        try:
            self._setup_socket(s, step)
        except OSError as e:
            s.close()
            raise can.CanInitializationError("%s: %s: %s" % (self._name, step[0], e.strerror or e),
                                             error_code=e.errno) from None
        except BaseException:
            s.close()
            raise
        return s

    def _setup_socket(self, s, step):
        """hal/can_loopback.c's lb_open(), option by option; step[0] names the
        call in progress for the error message."""
        step[0] = "SO_REUSEADDR"
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        # REUSEADDR alone lets nodes share the port; REUSEPORT also admits
        # nodes whose socket set only that one.
        try:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        except (AttributeError, OSError):
            pass
        # bound to the group, not INADDR_ANY: unicast traffic to the port stays out
        step[0] = "bind"
        s.bind((self._group, self._port))
        # a down lo (fresh network namespace) accepts the join but drops every
        # send; as in C, a failed query leaves the check to the first send
        try:
            ifr = fcntl.ioctl(s.fileno(), _SIOCGIFFLAGS, struct.pack("16sH14x", b"lo", 0))
            lo_up = struct.unpack_from("H", ifr, 16)[0] & _IFF_UP
        except OSError:
            lo_up = True
        if not lo_up:
            raise can.CanInitializationError("loopback: interface lo is down (ip link set lo up)")
        try:
            lo_index = socket.if_nametoindex("lo")
        except OSError:
            lo_index = 0  # the kernel then picks the interface by the 127.0.0.1 address
        mreqn = struct.pack("=4s4si", socket.inet_aton(self._group), socket.inet_aton("127.0.0.1"), lo_index)
        for step[0], opt, val in (("IP_ADD_MEMBERSHIP on lo", socket.IP_ADD_MEMBERSHIP, mreqn),
                                  ("IP_MULTICAST_IF lo", socket.IP_MULTICAST_IF, mreqn),
                                  ("IP_MULTICAST_TTL", socket.IP_MULTICAST_TTL, 0),
                                  ("IP_MULTICAST_LOOP", socket.IP_MULTICAST_LOOP, 1)):
            s.setsockopt(socket.IPPROTO_IP, opt, val)
        for opt in (_SO_RXQ_OVFL, _SO_TIMESTAMPNS):
            try:
                s.setsockopt(socket.SOL_SOCKET, opt, 1)
            except OSError:
                pass
        step[0] = "SO_RCVBUF"
        try:
            s.setsockopt(socket.SOL_SOCKET, _SO_RCVBUFFORCE, _RCVBUF_BYTES)
        except OSError:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, _RCVBUF_BYTES)
        self.stats.rcvbuf_bytes = s.getsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF)
        s.setblocking(False)

    #------------------------------------------------------------ receive

    def _recv_internal(self, timeout):
        deadline = None if timeout is None else time.monotonic() + timeout
        for _ in range(_SKIP_MAX):
            got = self._recv_dgram(deadline)
            if got is None:
                return None, False
            d, truncated, stamp = got
            result, frame = wire.decode(self._sender, d, truncated)
            if result == wire.OWN and (not self.receive_own_messages or frame is None):
                self.stats.rx_own += 1
                continue
            if result < 0:
                self._count_malformed(result)
                continue
            can_id, dlc, data, _ = frame
            self.stats.rx += 1
            if can_id & wire.ERR_FLAG:
                self.stats.rx_err_frames += 1
            return frame_to_message(can_id, dlc, data, stamp, self.channel, is_rx=result == wire.OK), False
        return None, False

    def _count_malformed(self, result):
        if result == wire.BAD_SIZE:
            self.stats.rx_bad_size += 1
        elif result == wire.BAD_HEADER:
            self.stats.rx_bad_header += 1
        else:
            self.stats.rx_bad_frame += 1
        self.stats.rx_malformed += 1

    def _recv_dgram(self, deadline):
        """(bytes, truncated, timestamp) of the next datagram, or None when the
        deadline passes first. Raises can.CanOperationError on a socket error."""
        while True:
            try:
                # one byte more than a datagram, so oversize ones show as such
                d, anc, flags, _ = self._sock.recvmsg(wire.DGRAM_SIZE + 1, _ANC_SPACE)
            except BlockingIOError:
                wait = None if deadline is None else deadline - time.monotonic()
                if wait is not None and wait <= 0:
                    return None
                try:
                    ready, _, _ = select.select([self._sock], [], [], wait)
                except (OSError, ValueError) as e:
                    raise can.CanOperationError("%s: select: %s" % (self._name, e)) from None
                if not ready:
                    return None
                continue
            except OSError as e:
                self.stats.rx_errors += 1
                self.stats.last_errno = e.errno or 0
                raise can.CanOperationError("%s: recvmsg: %s" % (self._name, e.strerror), error_code=e.errno) from None
            return d, bool(flags & socket.MSG_TRUNC), self._ancillary(anc)

    def _ancillary(self, anc):
        stamp = None
        for level, kind, data in anc:
            if level != socket.SOL_SOCKET:
                continue
            if kind == _SO_TIMESTAMPNS and len(data) >= _TIMESPEC.size:
                sec, nsec = _TIMESPEC.unpack_from(data)
                stamp = sec + nsec * 1e-9
            elif kind == _SO_RXQ_OVFL and len(data) >= 4:
                self.stats.rx_overflow = struct.unpack_from("@I", data)[0]
        return stamp if stamp is not None else time.time()

    #------------------------------------------------------------ send

    def send(self, msg, timeout=None):
        """Sends one frame. timeout None waits for room in the socket buffer
        as long as it takes, 0 not at all. Raises ValueError for a message
        the bus cannot carry, can.CanOperationError when the send fails."""
        can_id, dlc, data = message_to_frame(msg)
        d = wire.encode(self._sender, can_id, dlc, data)
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            try:
                n = self._sock.sendto(d, self._dest)
            except BlockingIOError as e:
                self.stats.last_errno = e.errno or 0
                if self._wait_writable(deadline):
                    continue
                self.stats.tx_full += 1
                raise can.CanOperationError("%s: send: socket buffer full" % self._name,
                                            error_code=errno.EAGAIN) from None
            except OSError as e:
                self.stats.last_errno = e.errno or 0
                if e.errno == errno.ENOBUFS:
                    if self._wait_until(deadline, 0.001):
                        continue
                    self.stats.tx_nobufs += 1
                else:
                    self.stats.tx_errors += 1
                raise can.CanOperationError("%s: send: %s" % (self._name, e.strerror), error_code=e.errno) from None
            if n != len(d):
                self.stats.tx_errors += 1
                self.stats.last_errno = errno.EMSGSIZE
                raise can.CanOperationError("%s: send: %d of %d bytes" % (self._name, n, len(d)))
            self.stats.tx += 1
            return

    def _wait_writable(self, deadline):
        wait = None if deadline is None else deadline - time.monotonic()
        if wait is not None and wait <= 0:
            return False
        _, ready, _ = select.select([], [self._sock], [], wait)
        return bool(ready)

    @staticmethod
    def _wait_until(deadline, step):
        """Sleeps step seconds unless the deadline comes first; False once it has passed."""
        if deadline is not None and time.monotonic() + step > deadline:
            return False
        time.sleep(step)
        return True

    #------------------------------------------------------------ the rest

    def fileno(self):
        return self._sock.fileno()

    def shutdown(self):
        if self._is_shutdown:
            return
        super().shutdown()
        self._sock.close()

    @staticmethod
    def _detect_available_configs():
        return [{"interface": "lindy", "channel": "loopback"}]
