#!/usr/bin/env bash
# loopfield set-up: installs what is missing (Debian packages, a Python virtual
# environment), then configures and builds. Safe to run again: it only does what is left.
#
#   scripts/setup.sh            packages + build
#   scripts/setup.sh --python   also the Python venv (.venv) with the test tools
#   scripts/setup.sh --packages-only [EXTRA ...]   the packages (and extra ones) only, no build
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build pkg-config binutils
  libglm-dev libopenexr-dev openexr libtinygltf-dev nlohmann-json3-dev libstb-dev
  libzfp-dev libzstd-dev libkissfft-dev libopenvdb-dev libboost-iostreams-dev libtbb-dev
  libcli11-dev libgtest-dev pybind11-dev libgif-dev
)
# What only the tests use, installed with --python (the test set-up).
TEST_PACKAGES=(
  mono-mcs mono-runtime                      # the C# layer's test (tests/csharp)
  g++-mingw-w64-x86-64-posix wine64          # the Windows build of the platform layer, run under wine
  godot3-server godot3 xvfb xauth libgl1-mesa-dri   # the Godot addon inside the engine, headless and rendered (tests/godot)
  blender python3-numpy                      # the Blender add-on with Blender's own Mantaflow and Cycles (tests/blender); Debian's Blender runs the system's Python, which needs NumPy for loopfield's module
)
PACKAGES_ONLY=0
[[ "${1:-}" == "--python" ]] && DEBIAN_PACKAGES+=("${TEST_PACKAGES[@]}")
if [[ "${1:-}" == "--packages-only" ]]; then
  PACKAGES_ONLY=1
  shift
  DEBIAN_PACKAGES+=("$@")
fi
BUILD_DIR=${LOOPFIELD_BUILD_DIR:-build}
JOBS=${LOOPFIELD_JOBS:-$(nproc)}
CMAKE_ARGS=()

missing=()
for p in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "setup: installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    apt-get install -y -q --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: missing Debian packages. Install them with:" >&2
    echo "  sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
fi

((PACKAGES_ONLY)) && exit 0

if [[ "${1:-}" == "--python" ]]; then
  if [[ ! -x .venv/bin/python ]]; then
    echo "setup: creating the Python virtual environment .venv"
    python3 -m venv .venv 2>/dev/null || {
      [[ $(id -u) -eq 0 ]] && apt-get install -y -q python3-venv >/dev/null && python3 -m venv .venv
    }
  fi
  .venv/bin/python -m pip install -q --disable-pip-version-check -r scripts/requirements-test.txt
  # Godot 3's GDNative C headers for the Godot addon, from the crate gdnative-sys (cargo's registry).
  if command -v cargo >/dev/null; then
    cargo fetch -q --manifest-path scripts/godot_headers/Cargo.toml || echo "setup: cargo could not fetch the GDNative headers; the Godot addon is not built" >&2
  else
    echo "setup: no cargo; the Godot addon is not built (install Rust to fetch its GDNative headers)" >&2
  fi
  # ctest's Python tests (the C ABI through ctypes) run with the venv's interpreter.
  CMAKE_ARGS+=(-DPython3_EXECUTABLE="$PWD/.venv/bin/python")
fi

mkdir -p "$BUILD_DIR"
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${CMAKE_ARGS[@]}" >"$BUILD_DIR/configure.log" 2>&1 || {
  cat "$BUILD_DIR/configure.log" >&2
  exit 1
}
cmake --build "$BUILD_DIR" -j "$JOBS"
