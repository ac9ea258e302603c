#!/usr/bin/env bash
# The firmware app links no simulator, and no layer includes upward (README "Layers"):
#   tests/check_firmware.sh BIN/lindy-ctl LIB/liblindy_sim.a OBJ_DIR
#
#   1. link line (BIN.link, written by the Makefile with the binary): no sim/ archive or
#      object, no MuJoCo, no OpenCV;
#   2. ldd: no MuJoCo, OpenCV or C++ standard library beyond what the core's Eigen backend
#      needs (libstdc++ is allowed, libmujoco / libopencv_* are not);
#   3. nm: no symbol the plant's archive defines is defined in the binary, and no MuJoCo
#      (mj_*, mjv_*) or OpenCV (cv::) symbol is referenced;
#   4. includes, from the compiler's own dependency files (-MMD, OBJ_DIR/**/*.d), so that
#      every header is the one the compiler opened: core/ opens only core/ headers; hal/
#      and the firmware app (tools/lindy_ctl.c, tools/ctl/, tools/pil/) open no sim/ header;
#      hal/ opens no tools/ header.
# Prints one line per check and every offender; exits 1 on any violation, 2 on bad usage.
set -uo pipefail

[ "$#" -eq 3 ] || { echo "usage: $0 BIN/lindy-ctl LIB/liblindy_sim.a OBJ_DIR" >&2; exit 2; }
bin=$1 sim=$2 objdir=$3
for f in "$bin" "$bin.link" "$sim"; do [ -e "$f" ] || { echo "check_firmware: $f missing" >&2; exit 2; }; done
[ -d "$objdir" ] || { echo "check_firmware: $objdir missing" >&2; exit 2; }
status=0
fail() { echo "check_firmware: $*"; status=1; }

# 1. link line
link=$(cat "$bin.link")
bad=$(tr ' ' '\n' <<<"$link" | grep -E 'liblindy_sim|/sim/|mujoco|opencv|liblindy_tools' || true)
[ -z "$bad" ] && echo "check_firmware: link line ok ($(tr ' ' '\n' <<<"$link" | grep -cE '\.(o|a)$') objects and archives)" ||
    fail "link line names: $(tr '\n' ' ' <<<"$bad")"

# 2. ldd
libs=$(ldd "$bin" 2>&1) || { fail "ldd failed: $libs"; libs=""; }
bad=$(grep -E 'mujoco|opencv' <<<"$libs" || true)
[ -z "$bad" ] && echo "check_firmware: ldd ok ($(grep -c '=>' <<<"$libs") shared libraries: $(awk '/=>/{print $1}' <<<"$libs" | tr '\n' ' '))" ||
    fail "ldd: $(tr '\n' ' ' <<<"$bad")"

# 3. nm: definitions shared with the plant's archive; MuJoCo and OpenCV references
defined=$(nm --defined-only -g "$bin" | awk 'NF>=3{print $3}' | sort -u)
simdefs=$(nm --defined-only -g "$sim" 2>/dev/null | awk 'NF>=3{print $3}' | sort -u)
common=$(comm -12 <(echo "$defined") <(echo "$simdefs"))
[ -n "$simdefs" ] || fail "no symbols read from $sim"
[ -z "$common" ] && echo "check_firmware: nm ok ($(wc -l <<<"$defined") global symbols, none of the plant's $(wc -l <<<"$simdefs"))" ||
    fail "symbols of sim/ in $bin: $(head -20 <<<"$common" | tr '\n' ' ')"
refs=$(nm -C "$bin" | grep -E ' (U|T|t|W) (mj_|mjv_|mjr_|cv::)' || true)
[ -z "$refs" ] || fail "MuJoCo/OpenCV symbols: $(head -5 <<<"$refs" | tr '\n' ' ')"

# 4. includes, per layer, from the dependency files
ndeps=0
check_deps() { # LABEL SOURCE_DIR_PATTERN FORBIDDEN_HEADER_REGEX
    local label=$1 pat=$2 forbid=$3 hits="" n=0
    while IFS= read -r d; do
        n=$((n + 1))
        h=$(sed -e 's/\\$//' "$d" | tr ' ' '\n' | grep -E '\.(h|hpp)$' | grep -E "$forbid" | sort -u || true)
        [ -n "$h" ] && hits="$hits ${d#"$objdir"/}: $(tr '\n' ' ' <<<"$h")"
    done < <(find "$objdir" -path "$pat" -name '*.d' | sort)
    ndeps=$((ndeps + n))
    [ "$n" -gt 0 ] || { fail "$label: no dependency files under $objdir"; return; }
    [ -z "$hits" ] && echo "check_firmware: includes of $label ok ($n files)" || fail "$label includes upward:$hits"
}
check_deps "core/" "$objdir/core/*" '(^|/)(hal|sim|tools|tests)/|lindy_[a-z_]*_t\.h$|/gen/'
check_deps "hal/" "$objdir/hal/*" '(^|/)(sim|tools)/'
check_deps "tools/ctl/" "$objdir/tools/ctl/*" '(^|/)sim/'
check_deps "tools/pil/" "$objdir/tools/pil/*" '(^|/)sim/'
check_deps "tools/lindy_ctl.c" "$objdir/tools/lindy_ctl.d" '(^|/)sim/'
exit $status
