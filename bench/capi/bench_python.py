#!/usr/bin/env python3
"""Batch sampling throughput from Python, against the C++ API in the same run.

    bench_python.py --bench path/to/loopfield_capi_bench [--points N] [--rounds R]

Runs the C++ benchmark first (it encodes the synthetic asset, saves it, and reports the
C ABI's rate relative to the C++ Sampler on it), then samples the same asset with the same
number of points from Python: the pybind11 module (Field.sample) and the C ABI through
ctypes (lf_sample_batch), interleaved. Rows: points per second, the ratio to the C ABI
in this process, and through the C++ benchmark's C ABI / C++ ratio, to the C++ API.
Needs the module importable (PYTHONPATH) and libloopfield.so loadable (LD_LIBRARY_PATH).
"""
import argparse
import ctypes as ct
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "tests", "python"))
import lf_ctypes as lf  # noqa: E402
import loopfield  # noqa: E402


def interleaved(rounds, variants):
    total = [0.0] * len(variants)
    for v in variants:
        v(-1)
    for r in range(rounds):  # forward, then reverse: no variant always runs after the same one
        for i in (range(len(variants)) if r % 2 == 0 else reversed(range(len(variants)))):
            v = variants[i]
            t0 = time.perf_counter()
            v(r)
            total[i] += time.perf_counter() - t0
    return [t / rounds for t in total]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bench", required=True)
    ap.add_argument("--points", type=int, default=1 << 20)
    ap.add_argument("--rounds", type=int, default=6)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        asset = os.path.join(tmp, "bench.lfld")
        run = subprocess.run([a.bench, "--save", asset, "--points", str(a.points), "--rounds", str(a.rounds), "--json"],
                             check=True, capture_output=True, text=True)
        native = json.loads(run.stdout.strip().splitlines()[-1])
        field = loopfield.open(asset)
        lib = lf.declare(lf.load_library())
        cf = lf.Fld()
        version = lib.lf_version()
        r = lib.lf_field_open(version, asset.encode(), None, ct.byref(cf))
        assert r == 0, lib.lf_last_error()
    lo, hi = (np.array(b) for b in field.bounds)
    pts = (lo + (hi - lo) * np.random.default_rng(12345).random((a.points, 3))).astype(np.float32)
    out = np.empty_like(pts)
    t_of = lambda r: 3.0 + 0.37 * (r + 1)  # noqa: E731

    def ctypes_batch(r):
        assert lib.lf_sample_batch(cf, t_of(r), lf.float_ptr(pts), a.points, lf.float_ptr(out)) == 0
    times = interleaved(a.rounds, [lambda r: field.sample(t_of(r), pts), ctypes_batch])
    same = np.array_equal(field.sample(t_of(0), pts), (ctypes_batch(0), out)[1])
    lib.lf_field_release(cf)

    # The C++ benchmark interleaves other variants (memcpy, dense) that evict the CPU caches, and
    # runs in another process: its absolute rates are not comparable with this process's. The
    # ratios are: Python's rates against the C ABI measured here (same process, same points,
    # same conditions), times the C ABI's ratio to the C++ API measured there.
    cpp = native["cpp_points_per_s"]
    capi_vs_cpp = native["capi_batch_points_per_s"] / cpp
    here_capi = a.points / times[1]
    print(f"{a.points} points per batch, codec {native['codec']}, {a.rounds} rounds")
    print(f"C++ benchmark: C ABI lf_sample_batch / C++ Sampler::sample_batch = {capi_vs_cpp:.3f}")
    print(f"{'':36s} {'points/s':>12s} {'vs C ABI here':>14s} {'vs C++ API':>11s}")
    for name, pps in (("Python ctypes lf_sample_batch", here_capi), ("Python loopfield Field.sample", a.points / times[0])):
        print(f"{name:36s} {pps:12.4g} {pps / here_capi:13.3f}x {pps / here_capi * capi_vs_cpp:10.3f}x")
    print("Python module and C ABI outputs are", "bit-identical" if same else "DIFFERENT")
    return 0 if same and native["identical"] else 1


if __name__ == "__main__":
    sys.exit(main())
