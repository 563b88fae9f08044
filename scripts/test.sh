#!/usr/bin/env bash
# Runs every test: the C++ suites through ctest, then the Python ones through pytest.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${LOOPFIELD_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$(nproc)"
if compgen -G "tests/*/test_*.py" >/dev/null; then
  LOOPFIELD_BUILD_DIR="$BUILD_DIR" .venv/bin/python -m pytest -q tests
fi
