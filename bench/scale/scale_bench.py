#!/usr/bin/env python3
"""How the tool's cost grows with the grid: wall time, CPU time, peak resident memory and bytes per
second of `loopfield bake` (to .lfld and to dense .npy) and `loopfield decode`, for cubes of 64^3,
128^3 and (with --sizes 64,128,256) 256^3 voxels, 109 frames, K = 60, n = 50.

Each command runs as its own process, so its peak RSS (from wait4) is its own. The baseline,
measured in the same run, is copying the input file (one read and one write of its bytes); each
row prints its time over that copy's, its peak RSS over the input's size, and MB/s of the dense
frames it makes or returns (K frames; the input's bytes for the copy).

    .venv/bin/python bench/scale/scale_bench.py [--cli build/samples/cli/loopfield] [--sizes 64,128]
        [--dir /tmp/loopfield-scale] [--frames 109] [--only NAME]
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

import numpy as np


def make_input(path, n, frames, seed=5):
    """A rising, swirling field: a few divergence-free Fourier modes drifting in time, written frame by
    frame into an .npy (memory: one frame)."""
    rng = np.random.default_rng(seed)
    z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float32),) * 3, indexing="ij")
    modes = []
    for _ in range(6):
        k = rng.uniform(-1, 1, 3).astype(np.float32) * (2 * np.pi / n) * rng.uniform(2, 6)
        a = np.cross(k, rng.uniform(-1, 1, 3).astype(np.float32))  # perpendicular to k: divergence-free
        modes.append((k, a / np.linalg.norm(a), rng.uniform(0.05, 0.2), rng.uniform(0, 2 * np.pi)))
    header = {"descr": "<f4", "fortran_order": False, "shape": (frames, n, n, n, 3)}
    with open(path, "wb") as f:
        np.lib.format.write_array_header_1_0(f, header)
        for t in range(frames):
            v = np.zeros((n, n, n, 3), np.float32)
            v[..., 2] = 0.5
            for k, a, omega, phase in modes:
                s = np.sin(k[0] * x + k[1] * y + k[2] * z - omega * t + phase)
                v += s[..., None] * a
            f.write(v.tobytes())


def run(cmd):
    """(wall seconds, CPU seconds, peak RSS bytes) of one child process."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    err = p.stderr.read().decode()
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{err}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", default="build/samples/cli/loopfield")
    ap.add_argument("--sizes", default="64,128")
    ap.add_argument("--frames", type=int, default=109)
    ap.add_argument("--dir", default="/tmp/loopfield-scale")
    ap.add_argument("--only", default="", help="run only the rows whose name contains this (e.g. '.lfld')")
    a = ap.parse_args()
    os.makedirs(a.dir, exist_ok=True)
    print(f"{'size':>5} {'command':<22} {'wall s':>8} {'CPU s':>8} {'peak RSS':>10} {'MB/s':>9}"
          f" {'/ copy':>7} {'RSS / input':>11}")
    loop = 60
    for n in (int(s) for s in a.sizes.split(",")):
        src = os.path.join(a.dir, f"in{n}.npy")
        if not os.path.exists(src) or os.path.getsize(src) < a.frames * n ** 3 * 12:
            make_input(src, n, a.frames)
        in_bytes = os.path.getsize(src)
        t0 = time.perf_counter()
        shutil.copyfile(src, src + ".copy")
        copy = time.perf_counter() - t0
        os.remove(src + ".copy")
        line = f"{0.5 * n},{0.5 * n},0.5 {0.5 * n},{0.5 * n},{n - 0.5}"
        bake = [a.cli, "bake", src, "--flowline", line, "--block-size", str(max(4, n // 3))]
        lfld, dense = os.path.join(a.dir, f"loop{n}.lfld"), os.path.join(a.dir, f"loop{n}.npy")
        loop_bytes = loop * n ** 3 * 12  # the dense frames a bake makes or a decode returns
        rows = [("copy the input", (copy, 0.0, 0), in_bytes)]
        for name, cmd, out in [("bake -> .lfld", bake + ["--out", lfld], lfld),
                               ("bake -> .npy", bake + ["--out", dense], dense),
                               ("bake --flowline auto", [a.cli, "bake", src, "--flowline", "auto", "--out", lfld], lfld),
                               ("decode .lfld -> .npy", [a.cli, "decode", lfld, "--out", dense], dense)]:
            if a.only in name:
                rows.append((name, run(cmd), loop_bytes))
        for name, (wall, cpu, rss), frame_bytes in rows:
            print(f"{n:>4}^3 {name:<22} {wall:8.2f} {cpu:8.2f} {rss / 2**20:9.0f}M {frame_bytes / wall / 2**20:9.0f}"
                  f" {wall / copy:7.2f} {rss / in_bytes:11.2f}")
        for f in (lfld, dense):
            if os.path.exists(f):
                os.remove(f)


if __name__ == "__main__":
    main()
