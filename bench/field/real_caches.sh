#!/usr/bin/env bash
# bench/field on real content: a fire and a smoke made with Blender's own Mantaflow (50 x 50 x 100,
# 120 frames each), each looped with the default bake (K = 60, start searched), and the demo's plume;
# each row against zfp's best and SZ3's whole-array ratio measured in the same run.
#
#   bench/field/real_caches.sh [WORK_DIR]       (default build/bench/field/real; caches kept and reused)
#
# Needs Blender (scripts/setup.sh --python installs it), the built tool and bench, and SZ3 for its
# baseline (.venv/bin/python -m pip install -r bench/requirements.txt).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${LOOPFIELD_BUILD_DIR:-build}
WORK=${1:-$BUILD/bench/field/real}
TOOL=$BUILD/samples/cli/loopfield
BENCH=$BUILD/bench/field/loopfield_field_bench
mkdir -p "$WORK"
command -v blender >/dev/null || { echo "real_caches: Blender is not installed (apt-get install blender)" >&2; exit 1; }
for kind in fire:BOTH smoke:SMOKE; do
  name=${kind%%:*} flow=${kind##*:}
  if [[ ! -f $WORK/$name.blend ]]; then
    echo "real_caches: simulating the $name with Blender (a few minutes)"
    blender -b --factory-startup -noaudio --python-exit-code 1 --python tests/blender/make_cache.py -- \
      "$WORK/$name.blend" "$WORK/${name}_cache" 100 120 "$flow" > "$WORK/$name.log"
  fi
  [[ -f $WORK/$name.npy ]] || "$TOOL" bake "$WORK/${name}_cache/data" --flowline auto --loop 60 --start auto \
    --out "$WORK/$name.npy" -q
done
inputs=("$WORK/fire.npy" "$WORK/smoke.npy")
[[ -f loopfield-demo/staggered.npy ]] && inputs+=(loopfield-demo/staggered.npy) ||
  echo "real_caches: no loopfield-demo/staggered.npy (make demo makes it); the plume is left out" >&2
for input in "${inputs[@]}"; do
  echo "== $input"
  PATH="$PWD/.venv/bin:$PATH" "$BENCH" --input "$input" --codecs zfp3d,zfp4d,pred --tolerances 0.01,0.001 --no-sz3-units
done
