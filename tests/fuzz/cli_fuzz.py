#!/usr/bin/python3
"""Fuzzes the command line of every tool (README "Fuzzing"): the tools parse
their options in static functions of their mains, out of libFuzzer's reach,
so this runs the binaries themselves, built with ASan and UBSan
(build/fuzz-cli/, tests/fuzz/fuzz.mk), on random argument vectors and
checks that each one exits 0, 1 or 2 (or another code its usage
documents) with no sanitizer report and no signal.

  cli_fuzz.py --bin build/fuzz-cli --runs N [--seed S] [--timeout S] [--json FILE]

An argument vector is up to 6 tokens drawn, with a seeded generator, from
the tool's own options (read from its --help), values that parsers get
wrong (empty, huge, negative, NaN, non-numeric, 5000 characters, format
directives), bus specs, robot and trajectory names, and files: copies of
the scenarios and of a calibration file, a missing path, a directory. Run
k of seed S is always the same vector, so a failure is repeated with
--seed S --only K.

Every run happens in a fresh folder under /tmp (its working directory,
where the scenario copies live and where any output goes), in a process
group of its own that is killed after --timeout seconds (a tool that
starts a real run or waits for a bus is not a failure: it counts as a
timeout), and in a private network namespace (unshare -n, lo up) when the
host allows one, so that no fuzzed tool talks to anything outside. Leak
reports are off: a tool that exits without freeing leaks nothing.
--realtime and --rt-prio are never given (mlockall under ASan would try to
lock its shadow memory). Exit status 0 when every run passed, 1 otherwise.
"""
import argparse
import glob
import json
import os
import random
import re
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
NEVER = {"--realtime", "--rt-prio"}
# Exit codes each tool documents; 0, 1, 2 for the others. lindy-observe: 3 when its plots fail;
# lindy-run: 3 when --video finds no ffmpeg or its video cannot be made.
EXIT_OK = {"lindy-observe": (0, 1, 2, 3), "lindy-run": (0, 1, 2, 3)}
SANITIZER = re.compile(r"(ERROR: AddressSanitizer|runtime error:|ERROR: LeakSanitizer|UndefinedBehaviorSanitizer)")
VALUES = ["", "0", "1", "-1", "2", "7", "2.5", "-0", "1e308", "-1e308", "1e-320", "nan", "inf", "-inf", "0x10",
          "18446744073709551616", "99999999999999999999", "3.", ".5", "1,5", "abc", "%s%n%x", "'\"\\", "x" * 5000,
          "quattro", "delta", "circle", "square", "halfcircle", "hold", "lissajous", "lockstep", "lcm", "playback",
          "stub", "can", "on", "off", "loopback", "auto", "socketcan:vcan0", "loopback:239.255.76.90:7990",
          "loopback:1.2.3.4:0", "loopback::", "udpm://239.255.76.91:7991?ttl=0", "memq://", "bogus://x",
          "cortex-m7", "cortex-m4", "123#DEADBEEF", "12345678#11.22", "123#R", "7FF#", "800#00", "##", "-"]


def tools(bin_dir):
    return sorted(os.path.basename(p) for p in glob.glob(os.path.join(bin_dir, "lindy-*")) if os.access(p, os.X_OK))


def options_of(path, env):
    """The tool's options, from its --help (stdout or stderr)."""
    try:
        p = subprocess.run([path, "--help"], capture_output=True, text=True, timeout=20, env=env)
        text = p.stdout + p.stderr
    except subprocess.TimeoutExpired:
        text = ""
    opts = set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text)) | set(re.findall(r"(?<![\w-])(-[a-zA-Z])\b", text))
    opts |= {"--help", "-h", "--", "--no-such-option", "-Z"}
    return sorted(opts - NEVER)


def files_in(work):
    """Inputs in the run's folder: the scenarios, a calibration file, a log, nothing and a folder."""
    sc = os.path.join(work, "sc")
    os.makedirs(sc, exist_ok=True)
    paths = []
    for p in sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.ini")))[:6]:
        shutil.copy(p, sc)
        paths.append(os.path.join(sc, os.path.basename(p)))
    cam = os.path.join(HERE, "corpus", "conf_camera", "quattro.ini")
    if os.path.exists(cam):
        shutil.copy(cam, os.path.join(sc, "camera.ini"))
        paths.append(os.path.join(sc, "camera.ini"))
    return paths + [os.path.join(work, "missing.ini"), work, os.path.join(work, "out"), "/dev/null", "out/x"]


def vector(rng, opts, files):
    args = []
    for _ in range(rng.randint(0, 6)):
        r = rng.random()
        if r < 0.55:
            o = rng.choice(opts)
            args.append(o)
            if rng.random() < 0.8:
                args.append(rng.choice(files) if rng.random() < 0.3 else rng.choice(VALUES))
        elif r < 0.8:
            args.append(rng.choice(files))
        else:
            args.append(rng.choice(VALUES))
    return args


def run_one(path, args, cwd, timeout, env):
    t0 = time.monotonic()
    p = subprocess.Popen([path] + args, cwd=cwd, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, env=env, start_new_session=True)
    try:
        _, err = p.communicate(timeout=timeout)
        status = p.returncode
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        _, err = p.communicate()
        status = "timeout"
    # a run that started lindy-plant and lindy-ctl may leave them in the group: end them too
    try:
        os.killpg(p.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    return status, err.decode(errors="replace"), time.monotonic() - t0


def in_private_netns():
    return os.environ.get("LINDY_CLI_FUZZ_NETNS") == "1"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bin", default="build/fuzz-cli")
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--timeout", type=float, default=3.0)
    ap.add_argument("--only", type=int, help="run number K alone (to repeat a failure)")
    ap.add_argument("--json")
    a = ap.parse_args()

    if not in_private_netns() and shutil.which("unshare") and shutil.which("ip"):
        probe = subprocess.run(["unshare", "-n", "true"], capture_output=True)
        if probe.returncode == 0:
            cmd = "ip link set lo up && exec " + " ".join(map(shlex.quote, [sys.executable] + sys.argv))
            env = dict(os.environ, LINDY_CLI_FUZZ_NETNS="1")
            return subprocess.run(["unshare", "-n", "sh", "-c", cmd], env=env).returncode
        print("cli_fuzz: no private network namespace here: the tools run on the host's loopback", file=sys.stderr)

    env = dict(os.environ)
    env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=0"
    env["UBSAN_OPTIONS"] = "print_stacktrace=1:halt_on_error=1:suppressions=" + os.path.join(HERE, "ubsan.supp")
    if os.path.exists("/usr/bin/llvm-symbolizer"):
        env["ASAN_SYMBOLIZER_PATH"] = "/usr/bin/llvm-symbolizer"
    a.bin = os.path.abspath(a.bin)
    names = tools(a.bin)
    if not names:
        print("cli_fuzz: no tools in " + a.bin, file=sys.stderr)
        return 1
    top = tempfile.mkdtemp(prefix="lindy-cli-fuzz-")
    opts = {n: options_of(os.path.join(a.bin, n), env) for n in names}
    res = {"seed": a.seed, "runs": 0, "timeout_s": a.timeout, "netns": in_private_netns(), "tools": {}, "failures": []}
    t0 = time.monotonic()
    try:
        for k in range(a.runs):
            rng = random.Random(a.seed * 1000003 + k)
            name = names[k % len(names)]
            if a.only is not None and k != a.only:
                continue
            work = os.path.join(top, "run%d" % k)
            os.makedirs(work)
            args = vector(rng, opts[name], files_in(work))
            status, err, dt = run_one(os.path.join(a.bin, name), args, work, a.timeout, env)
            shutil.rmtree(work, ignore_errors=True)
            t = res["tools"].setdefault(name, {"runs": 0, "exit": {}, "timeouts": 0})
            t["runs"] += 1
            res["runs"] += 1
            if status == "timeout":
                t["timeouts"] += 1
            else:
                t["exit"][str(status)] = t["exit"].get(str(status), 0) + 1
            bad = SANITIZER.search(err) is not None or (status != "timeout" and status not in EXIT_OK.get(name, (0, 1, 2)))
            if bad:
                res["failures"].append({"run": k, "tool": name, "argv": args, "status": status,
                                        "stderr_tail": err[-3000:]})
                print("cli_fuzz: FAIL run %d: %s %s -> %s" % (k, name, " ".join(repr(x) for x in args), status))
    finally:
        shutil.rmtree(top, ignore_errors=True)
    res["wall_s"] = round(time.monotonic() - t0, 1)
    if a.json:
        os.makedirs(os.path.dirname(os.path.abspath(a.json)), exist_ok=True)
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
            f.write("\n")
    for n in names:
        t = res["tools"].get(n)
        if t:
            print("cli_fuzz: %-20s %4d runs, exit %s, timeouts %d" % (n, t["runs"], t["exit"], t["timeouts"]))
    print("cli_fuzz: %d runs (seed %d), %d failures, %.1f s%s" % (res["runs"], a.seed, len(res["failures"]),
                                                               res["wall_s"], "" if res["netns"] else " (host network)"))
    return 1 if res["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
