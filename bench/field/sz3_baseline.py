#!/usr/bin/env python3
"""SZ3 baseline for bench/field: compresses a loop (.npy, shape (K, nz, ny, nx, 3), float32)
with SZ3 (PyPI `pysz`), per component, as one whole 4D array (no random access: how far
prediction can go) and as independent units of brick^3 voxels x frames (random access, like
loopfield's units). The error bound is the one loopfield uses: the largest vector error
|decoded - original| over all voxels and frames, relative to the largest speed. SZ3 bounds
each component; the script takes the largest per-component bound (up to sqrt(3) x E x vmax /
sqrt(3)) whose measured vector error still meets E, i.e. SZ3 at its best for the same bound.

Prints one JSON object: {"sz3_whole": {E: figures}, "sz3_units": {E: figures}}.
"""
import argparse
import json
import math
import sys
import time

import numpy as np

try:
    from pysz import sz, szConfig, szErrorBoundMode
except ImportError:  # the benchmark reports SZ3 as unavailable
    print(json.dumps({"error": "pysz is not installed (pip install pysz)"}))
    sys.exit(0)


def compress(array, bound):
    cfg = szConfig(array.shape)
    cfg.errorBoundMode = szErrorBoundMode.ABS
    cfg.absErrorBound = float(bound)
    t0 = time.perf_counter()
    buf, _ = sz.compress(np.ascontiguousarray(array), cfg)
    t1 = time.perf_counter()
    dec, _ = sz.decompress(buf, np.float32, array.shape)
    t2 = time.perf_counter()
    return buf.nbytes, dec, t1 - t0, t2 - t1


def run(data, bound, brick, group):
    """Compressed bytes, decoded array, encode and decode seconds; whole array when brick == 0."""
    out = np.empty_like(data)
    total = 0
    enc = dec = 0.0
    K, nz, ny, nx, _ = data.shape
    for c in range(3):
        comp = data[..., c]
        if brick == 0:
            n, d, te, td = compress(comp, bound)
            out[..., c] = d
            total, enc, dec = total + n, enc + te, dec + td
            continue
        for t in range(0, K, group):
            for z in range(0, nz, brick):
                for y in range(0, ny, brick):
                    for x in range(0, nx, brick):
                        block = comp[t:t + group, z:z + brick, y:y + brick, x:x + brick]
                        shape = tuple(s for s in block.shape if s > 1) or (1,)
                        n, d, te, td = compress(block.reshape(shape), bound)
                        out[t:t + group, z:z + brick, y:y + brick, x:x + brick, c] = d.reshape(block.shape)
                        total, enc, dec = total + n, enc + te, dec + td
    return total, out, enc, dec


def figures(data, tolerance, brick, group):
    vmax = float(np.sqrt((data.astype(np.float64) ** 2).sum(axis=-1)).max())
    limit = tolerance * vmax
    best = None
    # Largest per-component bound first; stop at the first that meets the vector bound.
    for factor in (1.7, 1.5, 1.3, 1.15, 1.0):
        bound = limit * factor / math.sqrt(3.0)
        total, out, enc, dec = run(data, bound, brick, group)
        err = np.sqrt(((out.astype(np.float64) - data) ** 2).sum(axis=-1))
        if err.max() <= limit:
            best = (total, err, enc, dec, factor)
            break
    if best is None:
        return {"error": "no bound met the tolerance"}
    total, err, enc, dec, factor = best
    mb = data.nbytes / 1e6
    return {
        "ratio": data.nbytes / total,
        "bytes": total,
        "max_rel_error": float(err.max() / vmax),
        "rms_rel_error": float(np.sqrt((err ** 2).mean()) / vmax),
        "encode_mb_s": mb / enc,
        "decode_gb_s": data.nbytes / 1e9 / dec,
        "bound_factor": factor,
    }


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--input", required=True, help="loop .npy, shape (K, nz, ny, nx, 3) float32")
    p.add_argument("--tolerances", default="0.01,0.001")
    p.add_argument("--brick", type=int, default=16)
    p.add_argument("--frames-per-group", type=int, default=8)
    p.add_argument("--no-units", action="store_true", help="skip the per-unit run (slow in Python)")
    a = p.parse_args()
    data = np.load(a.input).astype(np.float32)
    if data.ndim != 5 or data.shape[-1] != 3:
        sys.exit(f"{a.input}: shape {data.shape}, expected (K, nz, ny, nx, 3)")
    result = {"sz3_whole": {}, "sz3_units": {}}
    for t in (float(s) for s in a.tolerances.split(",")):
        key = repr(t)
        result["sz3_whole"][key] = figures(data, t, 0, 0)
        if not a.no_units:
            result["sz3_units"][key] = figures(data, t, a.brick, a.frames_per_group)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
