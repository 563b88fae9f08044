#!/usr/bin/env bash
# godot.headless: assembles a Godot project (the addon as built, tests/godot/project), writes the C
# ABI's reference values with the harness, and runs the engine's headless build on headless.gd.
# Passes on exit 0 and a PASS line; exits 77 (ctest: skipped) when the engine is not installed.
# Usage: run_headless.sh HARNESS ADDON_DIR PROJECT_SRC WORK_DIR ASSET
set -euo pipefail
harness=$1 addon=$2 project_src=$3 work=$4 asset=$5
godot=$(command -v godot3-server || true)
if [[ -z "$godot" ]]; then
  echo "godot.headless skipped: godot3-server is not installed (scripts/setup.sh --godot installs it on Debian)"
  exit 77
fi
rm -rf "$work"
mkdir -p "$work/data" "$work/addons"
cp -r "$project_src/." "$work/"
cp -r "$addon" "$work/addons/loopfield"
"$harness" "$asset" "$work"
log="$work/godot.log"
set +e
LANG=en_US.UTF-8 timeout 120 "$godot" --path "$work" -s res://tests/headless.gd --audio-driver Dummy >"$log" 2>&1
code=$?
set -e
cat "$log"
if [[ $code -ne 0 ]] || ! grep -q "^PASS godot.headless" "$log"; then
  echo "godot.headless failed: exit code $code (124: timed out)" >&2
  exit 1
fi
