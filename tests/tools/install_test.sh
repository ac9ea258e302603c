#!/usr/bin/env bash
# make install (README "Using the core elsewhere"): into a scratch prefix, then
# a program outside the tree built with nothing but pkg-config's flags for
# lindy-core, which runs the core (the model and the IKM at home) and prints
# the installed version; its numbers must be those of the same program built
# against the tree, the version the VERSION file's, and a wrong
# PKG_CONFIG_PATH must not find it.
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
cat >"$OUT/user/main.c" <<'CEOF'
#include <stdio.h>
#include <string.h>

#include "cycle/cycle.h"
#include "kin/kin.h"
#include "lindy_core_version.h"
#include "robot/model.h"

static lindy_model_t m;
static lindy_kin_t k;

int main(void)
{
    if (lindy_model_init(&m, &lindy_params_quattro, NULL) != LINDY_OK) return 2;
    if (lindy_kin_ikm(&m, lindy_params_quattro.home, &k) != LINDY_OK) return 3;
    printf("version %s %d.%d.%d\n", LINDY_CORE_VERSION, LINDY_CORE_VERSION_MAJOR, LINDY_CORE_VERSION_MINOR,
           LINDY_CORE_VERSION_PATCH);
    printf("q %.9f %.9f %.9f %.9f\n", k.q[0], k.q[1], k.q[2], k.q[3]);
    return 0;
}
CEOF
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
echo "install: $pass passed, $fail failed"
[ $fail -eq 0 ]
