#!/usr/bin/env bash
# Points per second through LoopField.sample_batch from GDScript in Godot's headless build, against
# lf_sample_batch from C on the same points in the same run (target: at least 0.8x).
# Usage: bench/godot/bench_godot.sh [ASSET.lfld] [POINTS] [REPEATS]   (after a build with the addon)
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${LOOPFIELD_BUILD_DIR:-$root/build}
asset=$(realpath "${1:-$root/loopfield-demo/staggered.lfld}")
points=${2:-100000} repeats=${3:-20}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/project/addons" "$work/project/bench"
cp -r "$build/samples/godot/project/addons/loopfield" "$work/project/addons/"
printf 'config_version=4\n' >"$work/project/project.godot"
cp "$root/bench/godot/bench.gd" "$work/project/bench/"
c_rate=$("$build/bench/godot/loopfield_godot_capi_rate" "$asset" "$work/points.bin" "$points" "$repeats")
gd_rate=$(LANG=en_US.UTF-8 LOOPFIELD_BENCH_POINTS=$points LOOPFIELD_BENCH_REPEATS=$repeats LOOPFIELD_BENCH_FILE="$work/points.bin" \
  LOOPFIELD_BENCH_ASSET="$asset" timeout 300 godot3-server --path "$work/project" -s res://bench/bench.gd --audio-driver Dummy |
  sed -n 's/^RATE //p')
python3 - "$c_rate" "$gd_rate" "$points" "$repeats" "$asset" <<'PY'
import sys
c, g, n, r, asset = float(sys.argv[1]), float(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
print(f"{asset}: {n} points x {r} batches, one thread")
print(f"  lf_sample_batch (C)              {c:12.4g} points/s   1.00x")
print(f"  LoopField.sample_batch (GDScript) {g:12.4g} points/s   {g / c:.2f}x")
PY
