#!/usr/bin/env python3
"""A lindy-run log (DIR/run.lcmlog) as an MCAP file for Foxglove:

    lcmlog_to_mcap.py RUN.lcmlog -o RUN.mcap [--types DIR] [--quiet]

Every message of the log keeps its own topic, JSON-encoded with a JSON schema
of its LCM type (the fields of hal/lcmtypes/*.lcm, arrays as arrays, byte
arrays as base64):

    /lindy/ground_truth   lindy.ground_truth_t   (LINDY_GROUND_TRUTH)
    /lindy/telemetry      lindy.ctl_telemetry_t  (LINDY_CTL_TELEMETRY), plus state_name
    /lindy/roi_request    lindy.roi_request_t    (LINDY_ROI_REQUEST)
    /lindy/roi_frame      lindy.roi_frame_t      (LINDY_ROI_FRAME), pixels cut to the w x h window
    /lindy/can            lindy.canbus_frame_t   (LINDY_CAN_FRAME), plus text (candump notation)

and the views Foxglove's panels draw, with the Foxglove schemas:

    /camera/roi           foxglove.RawImage (mono8), every image frame (status 0)
    /pose/true            foxglove.PoseInFrame, the plant's pose (frame "base")
    /pose/estimate        foxglove.PoseInFrame, the observer's (telemetry pose_est)
    /pose/reference       foxglove.PoseInFrame, the reference (telemetry pose_ref)

A pose on the wire [E_x, E_y, E_z, r_x, r_y, r_z] is the position E and the
rotation vector r (axis times angle, base frame) of the platform's
orientation; a four-axis robot's theta_z about the base z axis (the
nacelle's, README "Conventions") is r = (0, 0, theta_z). Message times
(log and publish time) are the log's event times: lindy-run writes them as
the run's start on the wall clock plus the sim time. The Foxglove timestamp
of an image is its exposure's middle on the same clock.

The log is input: an event on an unknown channel, or one whose payload does
not decode as its type (fingerprint, size), stops the conversion with exit
2 naming it, and so does a log cut short or with garbage between its events. The LCM Python types are those the build generates
(build/gen/python, lcm-gen -p); the packages mcap and lcm come from PyPI
(tools/vm/requirements.txt, installed in build/venv). Exit status: 0
written, 1 bad usage, 2 an unsound log or an unwritable output, 3 the mcap or
lcm package or the types are missing.
"""
import argparse
import base64
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
NO_PACKAGES = 3
STATES = ("BOOT", "INIT", "READY", "RUN", "STOPPING", "SAFE", "FAULT")  # lindy_sm_state_t


def die(code, msg):
    print("lcmlog_to_mcap: " + msg, file=sys.stderr)
    sys.exit(code)


def load_packages(types_dir):
    try:
        import lcm  # noqa: F401
        from mcap.writer import Writer  # noqa: F401
    except ImportError as e:
        die(NO_PACKAGES, "%s (pip install -r tools/vm/requirements.txt, or tools/vm/venv_setup.sh build/venv)" % e)
    if not os.path.isfile(os.path.join(types_dir, "lindy", "__init__.py")):
        die(NO_PACKAGES, "no Python LCM types in %s (make build writes build/gen/python)" % types_dir)
    sys.path.insert(0, types_dir)
    import lindy  # noqa: F401


def finite(v):
    """JSON has no NaN or Inf: they become null."""
    return v if not isinstance(v, float) or math.isfinite(v) else None


def fields(msg):
    """An LCM message as a JSON-able dict in its declared field order."""
    out = {}
    for k in msg.__slots__:
        v = getattr(msg, k)
        if isinstance(v, (bytes, bytearray)):
            out[k] = base64.b64encode(bytes(v)).decode("ascii")
        elif isinstance(v, (list, tuple)):
            out[k] = [finite(x) for x in v]
        else:
            out[k] = finite(v)
    return out


def json_type(v):
    if isinstance(v, bool):
        return {"type": "boolean"}
    if isinstance(v, int):
        return {"type": "integer"}
    if isinstance(v, float) or v is None:
        return {"type": ["number", "null"]}
    if isinstance(v, list):
        return {"type": "array", "items": json_type(v[0]) if v else {}}
    return {"type": "string"}


def schema_of(name, example, b64=()):
    """A JSON schema of one message dict (the types its fields have in the LCM type)."""
    props = {}
    for k, v in example.items():
        props[k] = {"type": "string", "contentEncoding": "base64"} if k in b64 else json_type(v)
    return {"title": name, "type": "object", "properties": props}


TIME = {"type": "object", "title": "time",
        "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0, "maximum": 999999999}}}
VEC3 = {"title": "foxglove.Vector3", "type": "object",
        "properties": {k: {"type": "number"} for k in ("x", "y", "z")}}
QUAT = {"title": "foxglove.Quaternion", "type": "object",
        "properties": {k: {"type": "number"} for k in ("x", "y", "z", "w")}}
RAW_IMAGE = {"title": "foxglove.RawImage", "description": "A raw image", "type": "object", "properties": {
    "timestamp": TIME, "frame_id": {"type": "string"}, "width": {"type": "integer", "minimum": 0},
    "height": {"type": "integer", "minimum": 0}, "encoding": {"type": "string"}, "step": {"type": "integer", "minimum": 0},
    "data": {"type": "string", "contentEncoding": "base64"}}}
POSE_IN_FRAME = {"title": "foxglove.PoseInFrame", "description": "A timestamped pose in a frame", "type": "object",
                 "properties": {"timestamp": TIME, "frame_id": {"type": "string"},
                                "pose": {"title": "foxglove.Pose", "type": "object",
                                         "properties": {"position": VEC3, "orientation": QUAT}}}}


def stamp(us):
    us = max(0, int(us))
    return {"sec": us // 1000000, "nsec": (us % 1000000) * 1000}


def pose_msg(t_us, pose):
    x, y, z, rx, ry, rz = (float(v) if math.isfinite(v) else 0.0 for v in pose[:6])
    # the unit quaternion of the rotation vector r: axis r / |r|, angle |r|
    # (for r = (0, 0, theta): z = sin(theta / 2), w = cos(theta / 2))
    ang = math.sqrt(rx * rx + ry * ry + rz * rz)
    s = math.sin(ang / 2) / ang if ang > 1e-12 else 0.5
    return {"timestamp": stamp(t_us), "frame_id": "base",
            "pose": {"position": {"x": x, "y": y, "z": z},
                     "orientation": {"x": s * rx, "y": s * ry, "z": s * rz, "w": math.cos(ang / 2)}}}


def can_text(m):
    """The frame in candump notation, as hal/can.h's lindy_can_frame_format() writes it."""
    eff, rtr, err = m.flags & 1, m.flags & 2, m.flags & 4
    ident = "%08X" % (m.id | (0x20000000 if err else 0)) if eff or err else "%03X" % m.id
    if rtr:
        return ident + "#R" + (str(m.dlc) if m.dlc else "")
    return ident + "#" + bytes(m.data[:m.dlc]).hex().upper()


class Out:
    """The MCAP writer with schemas and channels registered on first use, and counts per topic."""

    def __init__(self, f):
        from mcap.writer import Writer
        self.w = Writer(f)
        self.w.start(profile="", library="lindy lcmlog_to_mcap")
        self.schemas, self.channels, self.counts = {}, {}, {}

    def put(self, topic, schema, msg, t_ns):
        if topic not in self.channels:
            name = schema["title"]
            if name not in self.schemas:
                self.schemas[name] = self.w.register_schema(name=name, encoding="jsonschema",
                                                            data=json.dumps(schema).encode())
            self.channels[topic] = self.w.register_channel(topic=topic, message_encoding="json",
                                                           schema_id=self.schemas[name])
            self.counts[topic] = 0
        self.w.add_message(channel_id=self.channels[topic], log_time=t_ns, publish_time=t_ns,
                           sequence=self.counts[topic], data=json.dumps(msg, allow_nan=False).encode())
        self.counts[topic] += 1

    def finish(self, metadata):
        self.w.add_metadata("lindy", metadata)
        self.w.finish()


def convert(src, dst, quiet):
    import lcm
    import lindy
    types = {"LINDY_GROUND_TRUTH": (lindy.ground_truth_t, "/lindy/ground_truth"),
             "LINDY_CTL_TELEMETRY": (lindy.ctl_telemetry_t, "/lindy/telemetry"),
             "LINDY_ROI_REQUEST": (lindy.roi_request_t, "/lindy/roi_request"),
             "LINDY_ROI_FRAME": (lindy.roi_frame_t, "/lindy/roi_frame"),
             "LINDY_CAN_FRAME": (lindy.canbus_frame_t, "/lindy/can")}
    schemas = {}
    try:
        log = lcm.EventLog(src, "r")
    except (IOError, OSError) as e:
        die(2, "%s: %s" % (src, e))
    tmp = dst + ".part"
    events, first_us, last_us = 0, None, None
    size = log.size()
    with open(tmp, "wb") as f:
        out = Out(f)
        while True:
            # the reader resyncs over garbage and stops at an event cut short without a word: every
            # event must start where the last one ended, and the last end where the file does
            at = log.tell()
            e = log.read_next_event()
            if e is None:
                if at != size:
                    die(2, "%s: event %d at byte %d: cut short or not an LCM event (file %d bytes)" % (src, events, at, size))
                break
            if log.tell() - at != 28 + len(e.channel.encode()) + len(e.data):
                die(2, "%s: event %d: garbage before it at byte %d" % (src, events, at))
            if e.channel not in types:
                die(2, "%s: event %d: unknown channel '%.60s'" % (src, e.eventnum, e.channel))
            cls, topic = types[e.channel]
            try:
                m = cls.decode(e.data)
            except Exception as err:  # the generated decode raises ValueError (fingerprint) or struct.error (size)
                die(2, "%s: event %d (%s): does not decode as %s: %s" % (src, e.eventnum, e.channel, cls.__name__, err))
            t_us = e.timestamp
            t_ns = t_us * 1000
            epoch = t_us - m.timestamp_us  # the log's time base: its event time less the message's sim time
            d = fields(m)
            b64 = ()
            if e.channel == "LINDY_ROI_FRAME":
                n = m.w * m.h if m.status == 0 and 0 < m.w and 0 < m.h and m.w * m.h <= len(m.pixels) else 0
                d["pixels"] = base64.b64encode(bytes(m.pixels[:n])).decode("ascii")
                b64 = ("pixels",)
                if n:
                    mid = epoch + (m.exposure_start_us + m.exposure_end_us) // 2
                    out.put("/camera/roi", RAW_IMAGE, {"timestamp": stamp(mid), "frame_id": "camera", "width": m.w,
                                                       "height": m.h, "encoding": "mono8", "step": m.w,
                                                       "data": d["pixels"]}, t_ns)
            elif e.channel == "LINDY_CAN_FRAME":
                d["data"] = list(bytes(m.data[:m.dlc]))
                d["text"] = can_text(m)
            elif e.channel == "LINDY_CTL_TELEMETRY":
                d["state_name"] = STATES[m.state] if 0 <= m.state < len(STATES) else "?"
                out.put("/pose/estimate", POSE_IN_FRAME, pose_msg(t_us, m.pose_est), t_ns)
                out.put("/pose/reference", POSE_IN_FRAME, pose_msg(t_us, m.pose_ref), t_ns)
            elif e.channel == "LINDY_GROUND_TRUTH":
                out.put("/pose/true", POSE_IN_FRAME, pose_msg(t_us, m.pose), t_ns)
            if e.channel not in schemas:
                example = dict(d)
                if e.channel == "LINDY_CAN_FRAME":
                    example["data"] = [0]
                schemas[e.channel] = schema_of("lindy." + cls.__name__, example, b64)
            out.put(topic, schemas[e.channel], d, t_ns)
            events += 1
            first_us = t_us if first_us is None else first_us
            last_us = t_us
        out.finish({"source": os.path.basename(src), "events": str(events),
                    "first_utime": str(first_us), "last_utime": str(last_us)})
    os.replace(tmp, dst)
    if not quiet:
        print("lcmlog_to_mcap: %s: %d events -> %s (%.1f MB): %s" % (
            src, events, dst, os.path.getsize(dst) / 1e6,
            ", ".join("%s %d" % (t, n) for t, n in sorted(out.counts.items()))))
    return out.counts


def main():
    ap = argparse.ArgumentParser(description="A lindy-run log (run.lcmlog) as MCAP for Foxglove.")
    ap.add_argument("lcmlog")
    ap.add_argument("-o", "--output", help="the MCAP file (default: the log's name with .mcap)")
    ap.add_argument("--types", default=os.path.join(HERE, "..", "build", "gen", "python"),
                    help="the generated Python LCM types (default: the tree's build/gen/python)")
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args()
    dst = a.output or os.path.splitext(a.lcmlog)[0] + ".mcap"
    load_packages(a.types)
    if not os.path.isfile(a.lcmlog):
        die(2, "%s: no such file" % a.lcmlog)
    try:
        convert(a.lcmlog, dst, a.quiet)
    except OSError as e:
        die(2, "%s: %s" % (dst, e))
    finally:
        if os.path.exists(dst + ".part"):
            os.remove(dst + ".part")


if __name__ == "__main__":
    main()
