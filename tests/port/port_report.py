#!/usr/bin/env python3
"""Footprint, stack and instruction report of the port images -> PB/port.json.

The measured function is the firmware's 2 ms cycle, lindy_cycle_step
("cycle"), stepped over the lockstep run of tests/port/port_lockstep.h.
text, rodata, data, bss: sections of fw.elf, the image holding the cycle
model, the cycle state and the ROI buffer only (state_bytes: the cycle model,
the state and what they point to, port_fw_t). stack_max: painted high-water
mark of lindy_cycle_step in test.elf (from the SP at the call), the largest
over the run; stack_static: worst path below lindy_cycle_step from the
-fcallgraph-info=su files (newlib and libgcc frames are not in them: their
callees are listed; nor are alloca'd bytes: the functions with such a frame
below the root are listed); stack_fw_static: the same from fw.elf's main
(set-up and cycle), and ram_with_stack = data + bss + stack_fw_static, the RAM
a part needs with that stack. instr_per_cycle (the largest) and
instr_per_cycle_p50: the TCG plugin's windows, one per cycle, less the empty
window."""
import glob, json, os, re, statistics, subprocess, sys

PB = sys.argv[1]
CLOCK_HZ = {"cortex-m7": 400e6, "cortex-m4": 168e6}
CPU = {"m7": "cortex-m7", "m4": "cortex-m4"}


def sections(elf):
    out = subprocess.run(["arm-none-eabi-size", "-A", elf], capture_output=True, text=True, check=True).stdout
    s = {}
    for line in out.splitlines():
        f = line.split()
        if len(f) >= 2 and f[0].startswith(".") and f[1].isdigit():
            s[f[0]] = int(f[1])
    return s


def static_stack(objdir, root, skip):
    """Worst path below root over the .ci files whose names do not start with one of skip."""
    frames, edges, dynamic = {}, {}, set()
    for ci in glob.glob(os.path.join(objdir, "**", "*.ci"), recursive=True):
        if os.path.basename(ci).startswith(skip):
            continue
        txt = open(ci).read()
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?(\d+) bytes', txt):
            frames[m.group(1)] = max(frames.get(m.group(1), 0), int(m.group(2)))
        for m in re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?\d+ bytes \(dynamic', txt):
            dynamic.add(m.group(1))
        for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', txt):
            edges.setdefault(m.group(1), set()).add(m.group(2))
    memo, missing = {}, set()

    def worst(fn, seen):
        if fn in memo:
            return memo[fn]
        if fn in seen:
            return 0
        if fn not in frames:
            missing.add(fn)
            return 0
        best = max([worst(c, seen | {fn}) for c in edges.get(fn, ())] or [0])
        memo[fn] = frames[fn] + best
        return memo[fn]

    worst(root, set())
    return memo[root] if root in memo else 0, sorted(missing), sorted(f for f in memo if f in dynamic)


def state_sizes(elf):
    out = subprocess.run(["arm-none-eabi-nm", "-S", elf], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        f = line.split()
        if len(f) == 4 and f[3] == "g_fw":
            return int(f[1], 16)
    return 0


targets, rows = [], []
for t in ("m7", "m4"):
    for v in ("ref", "eigen"):
        d = os.path.join(PB, t, v)
        s = sections(os.path.join(d, "fw.elf"))
        text = s.get(".text", 0) + s.get(".ARM.exidx", 0)
        entry = {"cpu": CPU[t], "variant": v, "scalar": "double" if t == "m7" else "float",
                 "text": text, "rodata": s.get(".rodata", 0), "data": s.get(".data", 0), "bss": s.get(".bss", 0),
                 "state_bytes": state_sizes(os.path.join(d, "fw.elf"))}
        log = open(os.path.join(d, "test.log")).read() if os.path.exists(os.path.join(d, "test.log")) else ""
        m = re.search(r"port-stack: cycle (\d+) B over (\d+) cycles, program (\d+) B", log)
        entry["stack_max"] = int(m.group(1)) if m else None
        entry["stack_program"] = int(m.group(3)) if m else None
        other = "la_eigen" if v == "ref" else "la_ref"
        st, missing, dyn = static_stack(os.path.join(PB, t, "obj"), "lindy_cycle_step", (other,))
        entry["cycle"] = "lindy_cycle_step"
        entry["stack_static"] = st
        entry["stack_static_unknown_callees"] = missing
        entry["stack_static_dynamic_frames"] = dyn
        entry["stack_fw_static"] = static_stack(os.path.join(PB, t, "obj"), "main", (other, "target_main"))[0]
        entry["ram_with_stack"] = entry["data"] + entry["bss"] + entry["stack_fw_static"]
        windows = []
        ic = os.path.join(d, "icount.txt")
        if os.path.exists(ic):
            windows = [int(l.split()[2]) for l in open(ic) if l.startswith("window")]
        if len(windows) > 1:
            empty = windows[0]
            cyc = [w - empty for w in windows[1:]]
            entry["instr_per_cycle"] = max(cyc)
            entry["instr_per_cycle_p50"] = round(statistics.median(cyc))
            entry["instr_per_cycle_mean"] = round(sum(cyc) / len(cyc))
            entry["cycles_counted"] = len(cyc)
            clk = CLOCK_HZ[CPU[t]]
            entry["est_us_per_cycle"] = round(entry["instr_per_cycle"] / clk * 1e6, 1)
            entry["est_clock_hz"] = clk
        else:
            entry["instr_per_cycle"] = entry["instr_per_cycle_p50"] = None
        entry["golden"] = "passed" if re.search(r"^port: \d+ passed, 0 failed", log, re.M) else "failed"
        entry["golden_cases"] = {
            m.group(2): {"passed": m.group(1) == "ok", "max_rel_err": float(m.group(3)),
                         "host_ulp_spread": float(m.group(4)), "tolerance": float(m.group(5))}
            for m in re.finditer(r"^\s+(ok|FAIL)\s+(\w+): .*max rel err (\S+) \(host one-ulp spread (\S+), "
                                 r"tolerance (\S+)\)", log, re.M)}
        targets.append(entry)

GOALS = {"flash_bytes": 96 * 1024, "ram_bytes": 32 * 1024, "stack_bytes": 4096, "instr_per_cycle_m7": 200000,
         "cycle_us": 2000}


def misses(e):
    """The issue's goals this image misses. The static stack is a lower bound where frames are alloca'd or in
    newlib and libgcc, so it misses the goal whenever it exceeds it."""
    out = []
    if e["text"] + e["rodata"] > GOALS["flash_bytes"]:
        out.append("flash")
    if e["data"] + e["bss"] > GOALS["ram_bytes"]:
        out.append("RAM")
    if e["stack_max"] is None or e["stack_max"] > GOALS["stack_bytes"] or e["stack_static"] > GOALS["stack_bytes"]:
        out.append("stack")
    if e["instr_per_cycle"] is None or (e["cpu"] == "cortex-m7" and e["instr_per_cycle"] > GOALS["instr_per_cycle_m7"]):
        out.append("instructions")
    if e.get("est_us_per_cycle") is None or e["est_us_per_cycle"] > GOALS["cycle_us"]:
        out.append("time (estimate)")
    return out


for e in targets:
    e["goals_missed"] = misses(e)

doc = {"targets": targets,
       "goals": GOALS,
       "notes": "cycle: the measured function; text includes .ARM.exidx; RAM = data + bss, and bss holds the "
                "state structs (state_bytes) and the ROI buffer; ram_with_stack adds the worst static stack path "
                "of fw.elf's main; "
                "est_us_per_cycle is an ESTIMATE: executed instructions / clock, i.e. 1 instruction per cycle, "
                "with no cache, flash wait-state or FPU latency model (QEMU has no cycle model)."}
json.dump(doc, open(os.path.join(PB, "port.json"), "w"), indent=1)

print("\n%-10s %-6s %7s %7s %5s %6s %6s %9s %6s %8s %8s %8s %7s  %s" % (
    "cpu", "LA", "text", "rodata", "data", "bss", "state", "ram+stack", "stack", "stack.su", "instr50", "instrmax",
    "est us", "golden"))
for e in targets:
    print("%-10s %-6s %7d %7d %5d %6d %6d %9d %6s %8d %8s %8s %7s  %s" % (
        e["cpu"], e["variant"], e["text"], e["rodata"], e["data"], e["bss"], e["state_bytes"], e["ram_with_stack"],
        e["stack_max"], e["stack_static"], e["instr_per_cycle_p50"], e["instr_per_cycle"], e.get("est_us_per_cycle"),
        e["golden"]))
print("goals: flash (text+rodata) <= 98304, RAM (data+bss) <= 32768, stack <= 4096, instr/cycle <= 200000 (M7),"
      " estimated cycle <= 2000 us; measured: lindy_cycle_step")
for e in targets:
    print("  %s/%s: %s" % (e["cpu"], e["variant"],
                           "all goals met" if not e["goals_missed"] else "misses " + ", ".join(e["goals_missed"])))
print("est us: ESTIMATE at 400 MHz (M7) / 168 MHz (M4), 1 instruction per clock")
print("wrote %s" % os.path.join(PB, "port.json"))
