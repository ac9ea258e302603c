#!/usr/bin/env python3
"""Checks of lindy-plant's ground-truth log (--log: u32 LE length + the encoded
ground_truth_t, hal/lcmtypes/ground_truth_t.lcm) of a Gough-Stewart run, for
tests/sim/plant_gough_test.sh. Plain Python: the message is decoded with struct
(LCM's big-endian fields after the 8-byte fingerprint), the SE(3) circle of
sim/traj_se3.c is evaluated here again.

  gough_truth_check.py hold LOG      the CAN run holding home (lindy-cia402-master)
  gough_truth_check.py circle LOG    the playback of the SE(3) circle of circle.ini

Prints one line of measured figures, exits 1 with the failed checks."""
import math
import struct
import sys

FMT = ">qqi" + "d" * (6 * 5 + 18 * 2 + 3 + 6 + 1) + "qf"
FIELDS = (("pose", 6), ("pose_vel", 6), ("pose_acc", 6), ("q", 6), ("qd", 6), ("x_p", 18), ("x_a", 18),
          ("x_e", 3), ("tau", 6))


def read(path):
    d = open(path, "rb").read()
    out, i = [], 0
    while i < len(d):
        n = struct.unpack_from("<I", d, i)[0]
        if n != 8 + struct.calcsize(FMT):
            raise SystemExit("gough-truth: a message of %d bytes, not the 648 of ground_truth_t" % n)
        v = struct.unpack_from(FMT, d, i + 4 + 8)
        m = {"t_us": v[0], "seq": v[1], "n_legs": v[2]}
        j = 3
        for name, k in FIELDS:
            m[name] = list(v[j:j + k])
            j += k
        m["viol"], m["rejected"], m["bus_load"] = v[j], v[j + 1], v[j + 2]
        out.append(m)
        i += 4 + n
    return out


def rot_exp(r):
    a = math.sqrt(sum(x * x for x in r))
    if a < 1e-300:
        return [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    x, y, z = (c / a for c in r)
    c, s, v = math.cos(a), math.sin(a), 1 - math.cos(a)
    return [c + x * x * v, x * y * v - z * s, x * z * v + y * s,
            y * x * v + z * s, c + y * y * v, y * z * v - x * s,
            z * x * v - y * s, z * y * v + x * s, c + z * z * v]


def rot_angle(a, b):
    """The angle of a^T b (rad)."""
    tr = sum(a[3 * i + k] * b[3 * i + k] for i in range(3) for k in range(3))
    return math.acos(max(-1.0, min(1.0, (tr - 1) / 2)))


def mul_t(rot, v):
    """rot^T v"""
    return [sum(rot[3 * k + i] * v[k] for k in range(3)) for i in range(3)]


def se3_circle(home, diameter, speed, laps, amp):
    """E(t), E-dot(t), R(t) of lindy_traj_se3_eval() (sim/traj_se3.c)."""
    r = diameter / 2
    ramp = 2 * math.pi * r / speed
    cruise = (laps - 1) * ramp
    dur = 2 * ramp + cruise
    w, total = speed / r, 2 * math.pi * laps

    def phase(t):
        u, sign, base = t, 1, 0
        if t <= 0:
            return 0.0, 0.0
        if t >= dur:
            return total, 0.0
        if ramp < t < ramp + cruise:
            return w * ramp / 2 + w * (t - ramp), w
        if t >= ramp + cruise:
            u, sign, base = dur - t, -1, total
        c = math.pi / ramp
        return base + sign * 0.5 * w * (u - math.sin(c * u) / c), 0.5 * w * (1 - math.cos(c * u))

    def ev(t):
        p, pd = phase(t)
        e = [home[0] - r + r * math.cos(p), home[1] + r * math.sin(p), home[2]]
        ed = [-r * math.sin(p) * pd, r * math.cos(p) * pd, 0.0]
        c, b, a = (amp * math.sin((k + 1) * p) for k in range(3))
        ca, sa, cb, sb, cc, sc = math.cos(a), math.sin(a), math.cos(b), math.sin(b), math.cos(c), math.sin(c)
        rot = [ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc,
               sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc,
               -sb, cb * sc, cb * cc]
        return e, ed, rot
    return ev, dur


fails = []


def check(ok, what):
    if not ok:
        fails.append(what)


def common(m, periods):
    """Six motors, legs within their stroke, the pistons on their cylinders' axes, x_e turned by the
    same R as r says (the plant's xmat against the log of it), the loops closed."""
    check(len(m) == periods and [g["seq"] for g in m] == list(range(periods)), "%d messages, seq 0..%d" % (len(m), periods - 1))
    check(all(g["n_legs"] == 6 for g in m), "n_legs 6")
    check(all(0.42 < q < 0.68 for g in m for q in g["q"]), "every leg within its 0.42-0.68 m stroke")
    dot = min(sum(a * b for a, b in zip(g["x_p"][3 * i:3 * i + 3], g["x_a"][3 * i:3 * i + 3])) for g in m for i in range(6))
    check(dot > 1 - 1e-9, "x_p . x_a = %.12f: the piston off its cylinder's axis" % dot)
    xe0 = mul_t(rot_exp(m[0]["pose"][3:]), m[0]["x_e"])
    xe_dev = max(math.dist(mul_t(rot_exp(g["pose"][3:]), g["x_e"]), xe0) for g in m)
    check(xe_dev < 1e-12, "R(r)^T x_e constant (the home x_e): deviates by %.2e" % xe_dev)
    check(all(g["rejected"] == 0 for g in m), "no input rejected")
    return dot, xe_dev, max(g["viol"] for g in m)


def hold(path):
    m = read(path)
    dot, xe_dev, viol = common(m, 500)
    home = m[0]["pose"][:3]
    e_dev = max(math.dist(g["pose"][:3], home) for g in m)
    e_held = max(math.dist(g["pose"][:3], home) for g in m[50:])
    r_max = max(math.sqrt(sum(x * x for x in g["pose"][3:])) for g in m)
    # the drives enabled (period 4 on) until the master's disabling SYNC (the last period)
    tau_min = min(abs(t) for g in m[20:-1] for t in g["tau"])
    # the heartbeats (every 100 ms: six drives' and the master's) come in the periods k = 5 mod 50
    load = max(g["bus_load"] for g in m[20:-1] if g["seq"] % 50 != 5)
    load_hb = max(g["bus_load"] for g in m[20:-1] if g["seq"] % 50 == 5)
    # measured: E sags 4.2e-5 m while the drives enable and holds within 1.1e-6 m of home after
    # 0.1 s, |r| 7e-15 rad (the six legs pull alike), loops 3.3e-8 m, every leg's force 17.6 N at
    # least (18.35 N held), the bus at most 70.6-70.7 % busy in a SYNC cycle (six drives, TPDO2 every
    # 4th SYNC, staggered: sim/drive/bus_timing.h budgets 77 % with worst-case stuffing, no
    # heartbeats; the master's own heartbeat runs on the wall clock and may land in any cycle, one
    # frame, about 3 %), 85.8 % in the cycles that also carry the drives' six heartbeats
    check(e_dev < 8.5e-5, "E within 8.5e-5 m of home while the drives enable: %.2e" % e_dev)
    check(e_held < 2.5e-6, "E held within 2.5e-6 m of home after 0.1 s: %.2e" % e_held)
    check(r_max < 1e-6, "|r| held within 1e-6 rad: %.2e" % r_max)
    check(viol < 7e-8, "loop violation below 7e-8 m: %.2e" % viol)
    check(tau_min > 9.0, "every drive holds its leg once enabled: min |force| %.3f N" % tau_min)
    check(0.35 < load < 0.80, "bus load of six drives in (0.35, 0.80): %.3f" % load)
    check(load < load_hb < 0.95, "bus load with the heartbeats above it and within the period: %.3f" % load_hb)
    print("hold: E sags %.2e m, held within %.2e m, |r| %.2e rad, loops %.2e m, min |force| %.2f N, bus load max "
          "%.1f %% (%.1f %% with the heartbeats), x_p.x_a >= %.12f, x_e dev %.1e"
          % (e_dev, e_held, r_max, viol, tau_min, 100 * load, 100 * load_hb, dot, xe_dev))


def circle(path):
    m = read(path)
    dot, xe_dev, viol = common(m, 500)
    home = m[0]["pose"][:3]
    ev, dur = se3_circle(home, 0.1, 1.0, 1, 0.1)
    ep = er = evel = r_max = 0.0
    for g in m:
        e, ed, rot = ev(1e-6 * g["t_us"])
        ep = max(ep, math.dist(e, g["pose"][:3]))
        er = max(er, rot_angle(rot, rot_exp(g["pose"][3:])))
        evel = max(evel, math.dist(ed, g["pose_vel"][:3]))
        r_max = max(r_max, math.sqrt(sum(x * x for x in g["pose"][3:])))
    # measured: 82 um, 1.3 mrad, 4.9 mm/s off the circle's pose and velocity; |r| up to 0.149 rad;
    # loops 2.4e-6 m
    check(r_max > 0.1, "the platform turns: |r| max %.3f rad" % r_max)
    check(ep < 2e-4, "E within 2e-4 m of the circle: %.2e" % ep)
    check(er < 3e-3, "R within 3e-3 rad of the circle's: %.2e" % er)
    check(evel < 1e-2, "E-dot within 1e-2 m/s of the circle's: %.2e" % evel)
    check(viol < 5e-6, "loop violation below 5e-6 m: %.2e" % viol)
    check(dur < 1.0, "the circle ends within the run")
    print("circle (%.3f s): E off by %.2e m, R by %.2e rad, E-dot by %.2e m/s, |r| max %.3f rad, loops %.2e m"
          % (dur, ep, er, evel, r_max, viol))


if __name__ == "__main__":
    {"hold": hold, "circle": circle}[sys.argv[1]](sys.argv[2])
    for f in fails:
        print("gough-truth: FAILED " + f)
    sys.exit(1 if fails else 0)
