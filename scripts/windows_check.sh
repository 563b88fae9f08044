#!/usr/bin/env bash
# loopfield Windows cross-check, run on Linux:
#  (a) builds the runtime's platform layer (core/runtime/src/platform, Win32 path) with the atomic
#      file writer and tests/platform/platform_test.cpp for Windows x64 with MinGW-w64
#      (x86_64-w64-mingw32-g++-posix, libstdc++/libgcc/winpthread linked statically, so the .exe
#      needs only Windows' own DLLs), and checks that no other runtime source includes a POSIX header;
#  (b) compiles the C ABI headers (capi/include/loopfield.h, loopfield_bake.h when present) as C99
#      with x86_64-w64-mingw32-gcc -std=c99 -Wall -Wextra -Werror;
#  (c) runs the test .exe under wine64 in a fresh, temporary WINEPREFIX (WINEDEBUG=-all).
#
#   scripts/windows_check.sh [--out DIR] [--prefix WINEPREFIX] [--no-run]
#     --out DIR        where the .exe and objects go (default: build-mingw)
#     --prefix DIR     reuse this WINEPREFIX instead of a fresh one (kept afterwards; faster)
#     --no-run         (a) and (b) only
#   LOOPFIELD_WINE_TIMEOUT  seconds the wine run may take, prefix creation included (default 300)
#   MINGW_CXX, MINGW_CC, WINE64  the tools, when not the Debian ones
#
# Exit status: 0 all passed, 1 a step failed, 77 skipped (the cross compiler or wine64 is missing;
# Debian packages g++-mingw-w64-x86-64-posix and wine64).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
OUT=$ROOT/build-mingw
PREFIX=
RUN=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) OUT=$2; shift 2 ;;
    --prefix) PREFIX=$2; shift 2 ;;
    --no-run) RUN=0; shift ;;
    -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
    *) echo "windows_check: unknown argument $1" >&2; exit 2 ;;
  esac
done
TIMEOUT=${LOOPFIELD_WINE_TIMEOUT:-300}

skip() {
  echo "windows_check: SKIPPED: $*"
  exit 77
}
step() { echo "== $*"; }
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

# ---- tools
CXX=${MINGW_CXX:-x86_64-w64-mingw32-g++-posix}
command -v "$CXX" >/dev/null || skip "$CXX not found (Debian package g++-mingw-w64-x86-64-posix)"
CC=${MINGW_CC:-}
if [[ -z "$CC" ]]; then
  for c in x86_64-w64-mingw32-gcc x86_64-w64-mingw32-gcc-posix; do
    if command -v "$c" >/dev/null; then CC=$c; break; fi
  done
fi
[[ -n "$CC" ]] || skip "x86_64-w64-mingw32-gcc not found (Debian package gcc-mingw-w64-x86-64-posix)"
WINE=
WINESERVER=
if [[ $RUN == 1 ]]; then
  # Debian 12 installs wine64 as /usr/lib/wine/wine64; /usr/bin/wine64 only with the wine package.
  candidates=(wine64 /usr/lib/wine/wine64)
  [[ -n "${WINE64:-}" ]] && candidates=("$WINE64")  # WINE64=path: that one only
  for w in "${candidates[@]}"; do
    if command -v "$w" >/dev/null; then WINE=$(command -v "$w"); break; fi
  done
  [[ -n "$WINE" ]] || skip "wine64 not found (Debian package wine64)"
  for s in "$(dirname "$WINE")/wineserver" "$(dirname "$WINE")/wineserver64" wineserver; do
    if command -v "$s" >/dev/null; then WINESERVER=$(command -v "$s"); break; fi
  done
  command -v timeout >/dev/null || skip "timeout not found (Debian package coreutils)"
fi
mkdir -p "$OUT"
echo "windows_check: $CXX ($("$CXX" -dumpversion)), $CC, ${WINE:-no wine run}; output in $OUT"

# ---- (a) the platform layer and its test, for Windows x64
step "(a) no POSIX header in the runtime outside src/platform"
posix=$(grep -rnE '#[[:space:]]*include[[:space:]]*<(unistd|fcntl|dirent|dlfcn|pthread|poll|termios|sys/[a-z_]+)\.h>' \
  "$ROOT/core/runtime" --include='*.cpp' --include='*.hpp' --include='*.h' | grep -v '/src/platform/' || true)
if [[ -n "$posix" ]]; then
  echo "$posix"
  echo "windows_check: FAILED: POSIX headers outside core/runtime/src/platform" >&2
  exit 1
fi
echo "   none"

step "(a) build platform_test.exe"
RT=$ROOT/core/runtime
cmd=("$CXX" -std=c++17 -O2 -Wall -Wextra -Werror -I "$RT/include" -I "$RT/src"
  "$ROOT/tests/platform/platform_test.cpp" "$RT/src/platform/file_mapping_win32.cpp" "$RT/src/atomic_file.cpp"
  -static -static-libgcc -static-libstdc++ -o "$OUT/platform_test.exe")
echo "   ${cmd[*]#$ROOT/}"
# Rebuilt only when a source, a header or this script is newer than the .exe.
newer=
if [[ -f "$OUT/platform_test.exe" ]]; then
  newer=$(find "$ROOT/tests/platform" "$RT/src/platform" "$RT/src/atomic_file.cpp" "$RT/include" "$0" \
    -newer "$OUT/platform_test.exe" -type f -print -quit)
fi
if [[ -f "$OUT/platform_test.exe" && -z "$newer" ]]; then
  echo "   up to date"
else
  t0=$(now)
  "${cmd[@]}"
  echo "   built in $(elapsed "$t0" "$(now)") s: $(du -k "$OUT/platform_test.exe" | cut -f1) KiB"
fi
if command -v x86_64-w64-mingw32-objdump >/dev/null; then
  dlls=$(x86_64-w64-mingw32-objdump -p "$OUT/platform_test.exe" | awk '/DLL Name:/ { print $3 }' | sort -u | tr '\n' ' ')
  echo "   imports: $dlls"
  for d in $dlls; do
    case "${d,,}" in
      libstdc++*|libgcc*|libwinpthread*) echo "windows_check: FAILED: the .exe needs $d" >&2; exit 1 ;;
    esac
  done
fi

# ---- (b) the C ABI headers as C99
step "(b) C ABI headers as C99 ($CC -std=c99 -Wall -Wextra -Werror)"
headers=(loopfield.h)
[[ -f "$ROOT/capi/include/loopfield_bake.h" ]] && headers+=(loopfield_bake.h)
for h in "${headers[@]}"; do
  for define in "" "-DLOOPFIELD_CAPI_BUILD"; do  # as a user sees it (dllimport) and as the DLL does (dllexport)
    printf '#include "%s"\nint main(void) { return 0; }\n' "$h" |
      "$CC" -std=c99 -Wall -Wextra -Werror $define -I "$ROOT/capi/include" -x c -c - -o "$OUT/header_check.o"
    echo "   capi/include/$h ${define:-(as a user)}: ok"
  done
done
rm -f "$OUT/header_check.o"

[[ $RUN == 1 ]] || { echo "windows_check: built and compiled (not run: --no-run)"; exit 0; }

# ---- (c) run under wine64
step "(c) run platform_test.exe under wine64"
fresh=0
if [[ -z "$PREFIX" ]]; then
  PREFIX=$(mktemp -d "${TMPDIR:-/tmp}/loopfield-wine.XXXXXX")
  fresh=1
fi
export WINEPREFIX=$PREFIX WINEDEBUG=-all WINEARCH=win64
# No Mono or Gecko installer dialogs when the prefix is created.
export WINEDLLOVERRIDES="mscoree,mshtml="
unset DISPLAY
cleanup() {
  # Stop this prefix's wineserver (and only it), then remove a prefix made here.
  [[ -n "$WINESERVER" ]] && WINEPREFIX=$PREFIX "$WINESERVER" -k >/dev/null 2>&1 || true
  [[ $fresh == 1 ]] && rm -rf "$PREFIX"
  return 0
}
trap cleanup EXIT
echo "   WINEPREFIX=$PREFIX ($([[ $fresh == 1 ]] && echo fresh || echo reused)), timeout ${TIMEOUT} s"
t0=$(now)
set +e
timeout --kill-after=10 "$TIMEOUT" "$WINE" "$OUT/platform_test.exe" 2>&1 | tr -d '\r'
rc=${PIPESTATUS[0]}
set -e
t=$(elapsed "$t0" "$(now)")
if [[ $rc == 124 || $rc == 137 ]]; then
  echo "windows_check: FAILED: the wine run took longer than ${TIMEOUT} s" >&2
  exit 1
fi
if [[ $rc != 0 ]]; then
  echo "windows_check: FAILED: platform_test.exe exited with $rc under wine (${t} s)" >&2
  exit 1
fi
echo "windows_check: passed; the wine run took ${t} s ($([[ $fresh == 1 ]] && echo "a fresh prefix included" || echo "prefix reused"))"
