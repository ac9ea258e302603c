"""python-can interface for lindy's loopback CAN bus (hal/can.h "loopback[:GROUP:PORT]").

Registered as interface "lindy": can.Bus(interface="lindy", channel="loopback:239.255.76.69:7670").
"""
from .bus import ChannelError, LindyBus, LindyBusStats

__all__ = ["ChannelError", "LindyBus", "LindyBusStats"]
