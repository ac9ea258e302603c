#!/usr/bin/env bash
# Core-rule check on the core archives: usage tests/check_core_rules.sh ARCHIVE...
#
#   1. no object references the heap, stdio, process exit, assertions or the
#      C++ runtime (exceptions, operator new/delete): `nm -u` of every member;
#   2. no object has writable state: every allocated + writable section
#      (.data*, .bss*, .tdata/.tbss, .init_array, ...) has size 0, so the core
#      keeps all of its state in structs the caller owns.
#
# Prints one summary line per archive and every offender; exits 1 on any
# violation, 2 on bad usage or a missing tool.
set -euo pipefail

usage() { echo "usage: $0 ARCHIVE.a [ARCHIVE.a ...]" >&2; exit 2; }
[ "$#" -ge 1 ] || usage
for tool in nm readelf ar; do
  command -v "$tool" >/dev/null || { echo "check_core_rules: '$tool' not found (binutils)" >&2; exit 2; }
done

# Exact names, then name patterns (C++ operators and runtime).
FORBIDDEN_EXACT='malloc calloc realloc free aligned_alloc posix_memalign memalign valloc pvalloc
  printf fprintf sprintf snprintf vprintf vfprintf vsprintf vsnprintf dprintf puts fputs putchar putc fputc
  fopen fclose fwrite fread fflush perror
  exit _exit _Exit quick_exit atexit abort __assert_fail __assert_perror_fail'
FORBIDDEN_RE='^(_Znw|_Zna|_Zdl|_Zda|__cxa_|__gxx_personality|_Unwind_|_ZSt9terminate|_ZSt[0-9]+__throw_|__printf_chk|__fprintf_chk|__sprintf_chk|__snprintf_chk|__vfprintf_chk)'

status=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

forbidden_refs() {  # nm -A -u listing on stdin -> one offender line each
  # lines look like "archive:member.o:                 U symbol"
  awk -v exact="$FORBIDDEN_EXACT" -v re="$FORBIDDEN_RE" '
    BEGIN { n = split(exact, w, /[ \t\n]+/); for (i = 1; i <= n; i++) if (w[i] != "") bad[w[i]] = 1 }
    NF >= 2 && $(NF-1) == "U" {
      sym = $NF; sub(/@.*/, "", sym)       # symbol versions, as in malloc@GLIBC_2.2.5
      where = $1; sub(/:$/, "", where)
      if ((sym in bad) || sym ~ re) printf "  forbidden reference: %s in %s\n", sym, where
    }'
}

writable_sections() {  # readelf -S -W listing on stdin -> one offender line each
  # "File: lib.a(member.o)" precedes the section table of each member; rows are
  # "[Nr] Name Type Address Off Size ES Flg Lk Inf Al", Flg empty for some.
  awk '
    /^File: / { obj = $2; nobj++; next }
    /^ *\[ *[0-9]+\]/ {
      line = $0; sub(/^ *\[ *[0-9]+\] */, "", line)
      n = split(line, f, /[ \t]+/)
      if (n < 10) next
      name = f[1]; size = f[5]; flg = f[7]
      if (flg ~ /W/ && flg ~ /A/ && size !~ /^0+$/)
        printf "  writable section: %s (0x%s bytes, flags %s) in %s\n", name, size, flg, obj
    }'
}

for lib in "$@"; do
  if [ ! -f "$lib" ]; then echo "core-rules FAIL  $lib: no such archive" >&2; status=1; continue; fi
  if ! ar t "$lib" >"$tmp/members" 2>"$tmp/err"; then
    echo "core-rules FAIL  $lib: not an archive: $(head -1 "$tmp/err")" >&2; status=1; continue
  fi
  nobj=$(grep -c '\.o$' "$tmp/members" || true)
  if [ "$nobj" -eq 0 ]; then echo "core-rules FAIL  $lib: no object files" >&2; status=1; continue; fi
  if ! nm -A "$lib" >"$tmp/nm" 2>"$tmp/err" || ! readelf -S -W "$lib" >"$tmp/sec" 2>"$tmp/err"; then
    echo "core-rules FAIL  $lib: binutils could not read it: $(head -1 "$tmp/err")" >&2; status=1; continue
  fi
  nsym=$(wc -l <"$tmp/nm")
  nsec_obj=$(grep -c '^File: ' "$tmp/sec" || true)
  if [ "$nsec_obj" -ne "$nobj" ]; then
    echo "core-rules FAIL  $lib: readelf saw $nsec_obj of $nobj objects" >&2; status=1; continue
  fi
  forbidden_refs <"$tmp/nm" >"$tmp/bad"
  writable_sections <"$tmp/sec" >>"$tmp/bad"
  nbad=$(wc -l <"$tmp/bad")
  if [ "$nbad" -eq 0 ]; then
    printf 'core-rules ok    %-32s %3d objects, %5d symbols: no forbidden references, no writable data\n' \
      "$lib" "$nobj" "$nsym"
  else
    printf 'core-rules FAIL  %-32s %3d objects, %5d symbols: %d violation(s)\n' "$lib" "$nobj" "$nsym" "$nbad"
    cat "$tmp/bad"
    status=1
  fi
done
exit "$status"
