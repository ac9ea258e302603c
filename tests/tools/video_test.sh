#!/usr/bin/env bash
# lindy-run --video (README "The camera video"): a short lockstep run of the
# thesis circle with --video, then
#  - DIR/camera.mp4 is there, H.264 at 25 fps, the sensor's size (camera.ini),
#    with the frame count ffprobe counts equal to the run's span x 25 (+-1)
#    and to the rows of DIR/camera.csv; the rendered view within the
#    camera's noise of the recorded windows;
#  - a decoded frame in RUN has the ROI box's green on the ring just outside
#    the window camera.csv names for it, red (the fitted contours) inside that
#    window, cyan (the predicted ones) just beyond it, the recorded pixels in
#    the window, white text in the top left panel, and no overlay colour in a
#    corner far from any window;
#  - without ffmpeg (LINDY_FFMPEG naming none) lindy-run exits 3 before the
#    run, naming ffmpeg, and writes nothing; with an ffmpeg that fails it
#    exits 3 after the run, which is the same run (its telemetry hash the
#    video run's), and leaves no camera.mp4;
#  - lindy-video refuses a missing run directory and a bad --fps with exit 1.
set -u
RUN=build/bin/lindy-run
VID=build/bin/lindy-video
OUT=$(mktemp -d /tmp/lindy-video-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
fail=0; pass=0
ok() { echo "ok   video $1"; pass=$((pass + 1)); }
ko() { echo "FAIL video $1"; fail=$((fail + 1)); }

for t in ffmpeg ffprobe; do
    if ! command -v $t >/dev/null; then
        ko "$t not installed (make deps)"; echo "video: $pass passed, $fail failed"; exit 1
    fi
done

sed 's/^duration_s = .*/duration_s = 0.6/' scenarios/circle-2mps.ini >"$OUT/short.ini"
t0=$(date +%s.%N)
if ! "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/run" --quiet --no-plots --video >"$OUT/run.log" 2>&1; then
    ko "lindy-run --video exited non-zero"; sed 's/^/    /' "$OUT/run.log"
    echo "video: $pass passed, $fail failed"; exit 1
fi
t1=$(date +%s.%N)
grep '^lindy-video' "$OUT/run.log" | sed 's/^/    /'
echo "    lindy-run --video: $(awk "BEGIN { printf \"%.1f\", $t1 - $t0 }") s of wall time"
if [ -s "$OUT/run/camera.mp4" ] && [ -s "$OUT/run/camera.csv" ]; then ok "camera.mp4 and camera.csv written"
else ko "camera.mp4 or camera.csv missing"; fi
# the rendered view where the recorded windows go: within the camera's noise of them (read and shot
# noise alone differ by some 2.5 levels), so the robot is drawn where the camera saw it
d=$(sed -n 's/.*mean |difference| \([0-9.]*\) levels.*/\1/p' "$OUT/run.log")
if [ -n "$d" ] && awk "BEGIN { exit !($d < 4) }"; then ok "rendered view matches the recorded windows ($d levels)"
else ko "rendered view against the recorded windows: '$d' levels (want < 4)"; fi

probe=$(ffprobe -v error -select_streams v:0 -count_frames \
    -show_entries stream=codec_name,width,height,r_frame_rate,nb_read_frames -of default=nw=1 "$OUT/run/camera.mp4")
echo "$probe" | tr '\n' ' ' | sed 's/^/    /'; echo
if "$PY" - "$OUT/run" "$probe" <<'PYEOF'
import csv, json, re, sys
d, probe = sys.argv[1], dict(l.split("=", 1) for l in sys.argv[2].split("\n") if "=" in l)
cam = dict(re.findall(r"^(\w+) = (\S+)", open(d + "/camera.ini").read(), re.M))
cycles = json.load(open(d + "/metrics.json"))["cycles"]
rows = list(csv.DictReader(open(d + "/camera.csv")))
frames_csv = len({r["frame"] for r in rows})
want = (cycles - 1) * 0.002 * 25  # the run's span x the rate
n = int(probe["nb_read_frames"])
print("    %d frames (span x rate %.1f, camera.csv %d), %sx%s, %s, %s fps" % (
    n, want, frames_csv, probe["width"], probe["height"], probe["codec_name"], probe["r_frame_rate"]))
sys.exit(0 if abs(n - want) <= 1 and n == frames_csv and probe["width"] == cam["width_px"] and
         probe["height"] == cam["height_px"] and probe["codec_name"] == "h264" and probe["r_frame_rate"] == "25/1" else 1)
PYEOF
then ok "frame count, size, codec and rate"; else ko "frame count, size, codec or rate"; fi

# the first frame in RUN whose window is well inside the sensor, decoded to raw RGB
read -r frame win <<<"$("$PY" - "$OUT/run/camera.csv" <<'PYEOF'
import csv, sys
for r in csv.DictReader(open(sys.argv[1])):
    if r["state"] == "RUN" and r["window"] == "0":
        x, y, w, h = (int(r[k]) for k in "xywh")
        if 40 < x < 1024 - w - 40 and 200 < y < 1024 - h - 80:
            print(r["frame"], "%d,%d,%d,%d" % (x, y, w, h)); break
PYEOF
)"
if [ -z "${frame:-}" ]; then
    ko "no RUN frame with a window inside the sensor in camera.csv"
else
    ffmpeg -v error -y -i "$OUT/run/camera.mp4" -vf "select=eq(n\,$frame)" -vframes 1 -f rawvideo -pix_fmt rgb24 "$OUT/frame.rgb"
    if "$PY" - "$OUT/frame.rgb" "$win" "$OUT/run/camera.ini" <<'PYEOF'
import re, sys
cam = dict(re.findall(r"^(\w+) = (\S+)", open(sys.argv[3]).read(), re.M))
W, H = int(cam["width_px"]), int(cam["height_px"])
img = open(sys.argv[1], "rb").read()
assert len(img) == 3 * W * H, len(img)
x, y, w, h = map(int, sys.argv[2].split(","))
px = lambda u, v: img[3 * (v * W + u):3 * (v * W + u) + 3]
green = lambda p: p[1] > 150 and p[1] > p[0] + 80 and p[1] > p[2] + 80
red = lambda p: p[0] > 150 and p[0] > p[1] + 80 and p[0] > p[2] + 80
cyan = lambda p: p[2] > 150 and p[1] > 100 and p[2] > p[0] + 80
gray = lambda p: max(p) - min(p) < 30
# the outline: 2 px just outside the window, its corners left out (the chroma of the corner blocks bleeds)
ring = [(u, v) for u in range(x + 2, x + w - 2) for v in (y - 2, y - 1, y + h, y + h + 1)] + \
       [(u, v) for v in range(y + 2, y + h - 2) for u in (x - 2, x - 1, x + w, x + w + 1)]
inside = [(u, v) for v in range(y + 3, y + h - 3) for u in range(x + 3, x + w - 3)]
beyond = [(u, v) for v in range(y - 12, y + h + 12) for u in range(x - 12, x + w + 12)
          if not (x - 3 <= u < x + w + 3 and y - 3 <= v < y + h + 3)]
corner = [(u, v) for v in range(H - 120, H - 40) for u in range(W - 120, W - 40)]
panel = [(u, v) for v in range(0, 60) for u in range(0, 200)]
g = sum(green(px(u, v)) for u, v in ring) / len(ring)
r = sum(red(px(u, v)) for u, v in inside)
c = sum(cyan(px(u, v)) for u, v in beyond)
dark = sum(max(px(u, v)) < 60 for u, v in inside)
gi = sum(gray(px(u, v)) for u, v in inside) / len(inside)
k = sum(green(px(u, v)) or red(px(u, v)) or cyan(px(u, v)) for u, v in corner)
white = sum(min(px(u, v)) > 200 for u, v in panel)
print("    frame window %s: ring %.0f%% green, %d red px inside, %d cyan px beyond, %d dark (rod) and %.0f%% gray px "
      "inside, %d overlay px in the far corner, %d white px in the panel" % (sys.argv[2], 100 * g, r, c, dark, 100 * gi, k, white))
sys.exit(0 if g > 0.8 and r >= 40 and c >= 10 and dark >= 50 and gi > 0.7 and k == 0 and white > 200 else 1)
PYEOF
    then ok "frame $frame: ROI box, fitted and predicted lines, recorded pixels, status panel"
    else ko "frame $frame: overlay not where camera.csv puts the window"; fi
fi

# no ffmpeg: refused before the run, nothing written
msg=$(LINDY_FFMPEG=/nonexistent/ffmpeg "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/noff" --quiet --no-plots --video 2>&1); rc=$?
if [ $rc -eq 3 ] && grep -q "ffmpeg" <<<"$msg" && [ ! -e "$OUT/noff/metrics.json" ]; then ok "no ffmpeg: exit 3 before the run"
else ko "no ffmpeg: rc $rc, message: $msg"; fi

# an ffmpeg that fails: exit 3 after the run, the same run, no video
msg=$(LINDY_FFMPEG=/bin/false "$RUN" "$OUT/short.ini" --lockstep --bus loopback --out "$OUT/badff" --quiet --no-plots --video 2>&1); rc=$?
h1=$(grep -o '"telemetry_hash": "[0-9a-f]*"' "$OUT/run/metrics.json")
h2=$(grep -o '"telemetry_hash": "[0-9a-f]*"' "$OUT/badff/metrics.json" 2>/dev/null)
if [ $rc -eq 3 ] && grep -q "ffmpeg failed" <<<"$msg" && [ ! -e "$OUT/badff/camera.mp4" ] && [ ! -e "$OUT/badff/camera.mp4.part" ] &&
    [ -n "$h1" ] && [ "$h1" = "$h2" ]; then ok "failing ffmpeg: exit 3 after the run, the same run ($h1), no video"
else ko "failing ffmpeg: rc $rc, hashes '$h1' '$h2', message: $msg"; fi

# lindy-video's own refusals
msg=$("$VID" "$OUT/nonexistent" 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q "not a directory" <<<"$msg"; then ok "refuses a missing run directory"; else ko "missing dir: rc $rc, $msg"; fi
msg=$("$VID" "$OUT/run" --fps 0 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q -- "--fps" <<<"$msg"; then ok "refuses --fps 0"; else ko "--fps 0: rc $rc, $msg"; fi
mkdir -p "$OUT/empty"
msg=$("$VID" "$OUT/empty" 2>&1); rc=$?
if [ $rc -eq 1 ] && grep -q "metrics.json" <<<"$msg"; then ok "refuses a directory without a run"; else ko "empty dir: rc $rc, $msg"; fi

echo "video: $pass passed, $fail failed"
[ $fail -eq 0 ]
