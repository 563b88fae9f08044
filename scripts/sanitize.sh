#!/usr/bin/env bash
# The C++ and C test suites under sanitizers, each in a build of its own:
#   scripts/sanitize.sh            AddressSanitizer + UndefinedBehaviorSanitizer, every ctest test
#   scripts/sanitize.sh thread     ThreadSanitizer, the sampling, bake and C ABI tests
# A report stops the test that made it (-fno-sanitize-recover), so any report fails the run.
# The Python tests are left to the plain build (the interpreter would need the runtime preloaded),
# with the faults tests that load the C ABI through ctypes, and so is the install check (its
# consumer project links without the sanitizers).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --packages-only
KIND=${1:-address}
case "$KIND" in
  address) SANITIZE=address,undefined; BUILD_DIR=${LOOPFIELD_ASAN_BUILD_DIR:-build-asan}; TARGETS=(all); TESTS=. ;;
  thread) SANITIZE=thread; BUILD_DIR=${LOOPFIELD_TSAN_BUILD_DIR:-build-tsan}
    TARGETS=(loopfield_core_tests loopfield_field_tests loopfield_sampler_cache_tests loopfield_capi_c_test
      loopfield_capi_stress_test)
    TESTS='^(ThreadPool|FieldDecode|FramePlayer|Flame|Bake|Choose|Projection|PressureSolver|Sampler|Layouts/SamplerCache|capi\.c_test|CapiStress)' ;;
  *) echo "usage: scripts/sanitize.sh [address|thread]" >&2; exit 2 ;;
esac
mkdir -p "$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOOPFIELD_SANITIZE="$SANITIZE" \
  -DLOOPFIELD_BUILD_BENCHMARKS=OFF -DLOOPFIELD_BUILD_PYTHON=OFF >"$BUILD_DIR/configure.log" 2>&1 || {
  cat "$BUILD_DIR/configure.log" >&2
  exit 1
}
cmake --build "$BUILD_DIR" -j "${LOOPFIELD_JOBS:-$(nproc)}" --target "${TARGETS[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "${LOOPFIELD_JOBS:-$(nproc)}" -E '^(python\.|Install\.|faults\.(bad_input|nothing_lost))' -R "$TESTS"
