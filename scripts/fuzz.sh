#!/usr/bin/env bash
# Fuzzing: builds the libFuzzer targets of tests/fuzz with Clang, ASan and UBSan in a build of its
# own, runs every seed and kept crash input once (ctest label regression), then fuzzes each target
# for LOOPFIELD_FUZZ_SECONDS (default 60; ctest label fuzz). A crash fails the run; the input is in
# the build's tests/fuzz folder (keep it in tests/fuzz/regressions/<target>/).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --packages-only clang-14 libclang-rt-14-dev libomp-14-dev
BUILD_DIR=${LOOPFIELD_FUZZ_BUILD_DIR:-build-fuzz}
SECONDS_EACH=${LOOPFIELD_FUZZ_SECONDS:-60}
mkdir -p "$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DLOOPFIELD_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 -DLOOPFIELD_FUZZ_SECONDS="$SECONDS_EACH" \
  -DLOOPFIELD_BUILD_TESTS=OFF -DLOOPFIELD_BUILD_SAMPLES=OFF -DLOOPFIELD_BUILD_BENCHMARKS=OFF \
  -DLOOPFIELD_BUILD_PYTHON=OFF >"$BUILD_DIR/configure.log" 2>&1 || { cat "$BUILD_DIR/configure.log" >&2; exit 1; }
cmake --build "$BUILD_DIR" -j "${LOOPFIELD_JOBS:-$(nproc)}"
ctest --test-dir "$BUILD_DIR" -L regression --output-on-failure
ctest --test-dir "$BUILD_DIR" -L fuzz --output-on-failure -j "${LOOPFIELD_JOBS:-$(nproc)}"
