#!/usr/bin/env bash
# godot.render: bakes a small demo (the default and the simple loop), then the windowed Godot under
# xvfb-run with Mesa's llvmpipe renders the addon's particles over both at four loop frames; the
# PNGs stay in WORK_DIR. Exits 77 (ctest: skipped) when Godot's windowed build or Xvfb is missing.
# Usage: run_render.sh CLI ADDON_DIR DEMO_SCENES PROJECT_SRC WORK_DIR
set -euo pipefail
cli=$1 addon=$2 scenes=$3 project_src=$4 work=$5
godot=$(command -v godot3 || true)
if [[ -z "$godot" || -z "$(command -v xvfb-run || true)" ]]; then
  echo "godot.render skipped: needs godot3 and xvfb-run (scripts/setup.sh --python installs them on Debian)"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work/project/addons" "$work/out"
cp -r "$project_src/." "$work/project/"
cp -r "$addon" "$work/project/addons/loopfield"
cp -r "$scenes" "$work/project/demo"
"$cli" demo --out "$work/demo" --size 16,16,32 --frames 60 --loop 12 --blocks 10 --no-flame --particles 0 -q >"$work/demo.log"
cp "$work/demo/staggered.lfld" "$work/demo/simple.lfld" "$work/project/demo/"
log="$work/godot.log"
set +e
LANG=en_US.UTF-8 LIBGL_ALWAYS_SOFTWARE=1 LOOPFIELD_GODOT_OUT="$work/out" \
  xvfb-run -a -s "-screen 0 640x480x24" timeout 120 "$godot" --path "$work/project" -s res://tests/render.gd \
  --audio-driver Dummy --resolution 480x320 >"$log" 2>&1
code=$?
set -e
cat "$log"
if [[ $code -ne 0 ]] || ! grep -q "^PASS godot.render" "$log"; then
  echo "godot.render failed: exit code $code (124: timed out)" >&2
  exit 1
fi
