#!/usr/bin/env bash
# Runs every test: the C++ suites (and the C ABI through ctypes) with ctest, then
# installs the Python module into .venv with `pip install .` and runs pytest on it.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${LOOPFIELD_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
echo "test: pip install . (the Python module, into .venv)"
.venv/bin/python -m pip install -q --disable-pip-version-check .
LOOPFIELD_BUILD_DIR="$BUILD_DIR" LOOPFIELD_CLI="$BUILD_DIR/samples/cli/loopfield" \
  .venv/bin/python -m pytest -q -p no:cacheprovider tests
