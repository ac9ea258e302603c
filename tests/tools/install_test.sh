#!/usr/bin/env bash
# make install (README "Using the core elsewhere"): into a scratch prefix, then
# the installed binaries (an installed lindy-run runs a short circle with its
# plots, away from the tree), and examples/home.c built outside the tree with
# nothing but pkg-config's flags for lindy-core, which runs the core (the
# model and the IKM at home) and prints the installed version; its numbers
# must be those of the same program built against the tree, the version the
# VERSION file's, and a wrong PKG_CONFIG_PATH must not find it.
set -u
OUT=$(mktemp -d /tmp/lindy-install-test.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
fail=0; pass=0
ok() { echo "ok   install $1"; pass=$((pass + 1)); }
ko() { echo "FAIL install $1"; fail=$((fail + 1)); }

if make --no-print-directory install PREFIX="$OUT/prefix" >"$OUT/install.log" 2>&1; then ok "make install"
else ko "make install failed"; sed 's/^/    /' "$OUT/install.log"; echo "install: $pass passed, $fail failed"; exit 1; fi
v=$(cat VERSION)
api=${v%.*}
for f in lib/liblindy_core.a lib/pkgconfig/lindy-core.pc "include/lindy-$api/cycle/cycle.h" \
         "include/lindy-$api/lindy_types.h" "include/lindy-$api/lindy_core_version.h"; do
    if [ -s "$OUT/prefix/$f" ]; then pass=$((pass + 1)); else ko "missing $f"; fi
done
# every core header, none of the rest of the tree
nh=$(find core -name '*.h' | wc -l); ni=$(find "$OUT/prefix/include/lindy-$api" -name '*.h' | wc -l)
if [ "$ni" -eq $((nh + 1)) ]; then ok "$ni headers (the core's $nh and the version)"; else ko "$ni headers installed, core has $nh"; fi

export PKG_CONFIG_PATH="$OUT/prefix/lib/pkgconfig"
if [ "$(pkg-config --modversion lindy-core 2>/dev/null)" = "$v" ]; then ok "pkg-config finds lindy-core $v"
else ko "pkg-config --modversion: '$(pkg-config --modversion lindy-core 2>&1)', VERSION $v"; fi
if PKG_CONFIG_PATH="$OUT/nowhere" pkg-config --variable=prefix lindy-core 2>/dev/null | grep -q "$OUT"; then
    ko "found the scratch install without its PKG_CONFIG_PATH"
else ok "not found without its PKG_CONFIG_PATH"; fi

mkdir -p "$OUT/user"
cp examples/home.c "$OUT/user/main.c"
if (cd "$OUT/user" && cc -std=c11 -Wall -Wextra -Werror main.c $(pkg-config --cflags lindy-core) \
        $(pkg-config --libs --static lindy-core) -o user) >"$OUT/cc.log" 2>&1; then ok "a program built with pkg-config's flags only"
else ko "build against the install failed"; sed 's/^/    /' "$OUT/cc.log"; fi
if [ -x "$OUT/user/user" ] && "$OUT/user/user" >"$OUT/user.out" 2>&1; then
    if grep -qx "version $v $v" "$OUT/user.out"; then
        ok "installed version $v"
    else ko "version line: $(head -1 "$OUT/user.out")"; fi
    # the same numbers as the same program built against the tree's own headers and library
    if cc -std=c11 -Wall -Wextra -Werror -Icore -I"$OUT/prefix/include/lindy-$api" "$OUT/user/main.c" build/lib/liblindy_core.a -lm \
        -o "$OUT/user/tree" 2>"$OUT/cc2.log" && "$OUT/user/tree" >"$OUT/tree.out" && cmp -s "$OUT/user.out" "$OUT/tree.out" &&
        grep -q '^q [-0-9]' "$OUT/user.out"; then ok "home joints $(grep '^q ' "$OUT/user.out" | cut -c3-), as the tree's"
    else ko "installed and in-tree builds differ: $(cat "$OUT/user.out" "$OUT/tree.out" "$OUT/cc2.log" 2>/dev/null | tr '\n' ' ')"; fi
else ko "the program did not run: $(cat "$OUT/user.out" 2>/dev/null)"; fi
# DESTDIR stages the same tree under another root, with the prefix in the .pc unchanged
if make --no-print-directory install PREFIX=/opt/lindy DESTDIR="$OUT/stage" >/dev/null 2>&1 &&
    grep -qx 'prefix=/opt/lindy' "$OUT/stage/opt/lindy/lib/pkgconfig/lindy-core.pc" &&
    [ -s "$OUT/stage/opt/lindy/lib/liblindy_core.a" ]; then ok "DESTDIR staging"
else ko "DESTDIR staging"; fi
# the binaries and what they read from share/lindy: an installed lindy-run, away from the tree,
# runs a short lockstep circle with its plots
for b in lindy-run lindy-plant lindy-ctl lindy-observe lindy-replay lindy-video lindy-candump; do
    if [ -x "$OUT/prefix/bin/$b" ] && "$OUT/prefix/bin/$b" --version | grep -q "^$b $v "; then pass=$((pass + 1))
    else ko "bin/$b missing or without its version"; fi
done
for f in share/lindy/plot_run.py share/lindy/plot_observe.py share/lindy/lindy_drive.eds share/lindy/lcmtypes/roi_frame_t.lcm; do
    if [ -s "$OUT/prefix/$f" ]; then pass=$((pass + 1)); else ko "missing $f"; fi
done
sed 's/^duration_s = .*/duration_s = 0.3/' scenarios/circle-2mps.ini >"$OUT/short.ini"
if (cd "$OUT" && "$OUT/prefix/bin/lindy-run" short.ini --lockstep --bus loopback --out run --quiet >run.log 2>&1) &&
    grep -q '"final_state": "READY"' "$OUT/run/metrics.json" && head -c 8 "$OUT/run/path3d.png" | grep -q PNG; then
    ok "the installed lindy-run: READY, with its plots"
else ko "the installed lindy-run: $(tail -3 "$OUT/run.log" 2>/dev/null | tr '\n' ' ')"; fi
echo "install: $pass passed, $fail failed"
[ $fail -eq 0 ]
