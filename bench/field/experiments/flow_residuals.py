#!/usr/bin/env python3
"""Does following the flow predict a looped field's frames in time better than the plain mean?

    flow_residuals.py LOOP.npy FPS VOXEL_SIZE [TOLERANCE]      (needs numpy and scipy)

LOOP.npy: (K, nz, ny, nx, 3) float32 in world units per second. For each dyadic step s (1, 2, 4)
and each frame t predicted from t - s and t + s, as pred's time scheme does, the residual of:

  copy, mean          F[t] - F[t-s], F[t] - (F[t-s] + F[t+s]) / 2
  warp_copy, warp     the same with F[t-s] sampled at x - a s v(x) and F[t+s] at x + a s v(x)
                      (trilinear, clamped to the 16^3 brick as a unit decoder would have to),
                      v the mean of the two references at x, a = alpha / (fps h) voxels per
                      frame per unit of speed, alpha 0.5 and 1
  space               F[t] minus the mean of its two x neighbours (a stand-in for the spatial
                      prediction of pred's finest level)

and, prefixed `space_`, the same spatial stand-in applied to each time residual (what is left
after both predictions: pred codes that). Printed: rms and the order-0 entropy of the residual in
bins of 2e, e = TOLERANCE x the largest speed / sqrt(3), in bits per value.
"""
import sys

import numpy as np
from scipy.ndimage import map_coordinates

from residuals import entropy, space

BRICK = 16

frames = np.load(sys.argv[1]).astype(np.float32)
fps, voxel_size = float(sys.argv[2]), float(sys.argv[3])
tolerance = float(sys.argv[4]) if len(sys.argv) > 4 else 0.01
K, nz, ny, nx, _ = frames.shape
speed = np.sqrt((frames ** 2).sum(-1))
e = tolerance * speed.max() / np.sqrt(3)
voxels_per_frame = 1.0 / (fps * voxel_size)
print(f"K = {K}, {nx} x {ny} x {nz}, rms speed {np.sqrt((speed ** 2).mean()) * voxels_per_frame:.3g} voxels a frame")


def entropy_with_bins(residual):
    return entropy(residual, e)


zz, yy, xx = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
position = (xx, yy, zz)
brick_lo = [(c // BRICK) * BRICK for c in position]
brick_hi = [np.minimum(lo + BRICK - 1, n - 1) for lo, n in zip(brick_lo, (nx, ny, nz))]


def sample_along(reference, displacement):
    """reference sampled at x + displacement (voxels, x y z components), clamped to x's brick."""
    p = [np.clip(c + displacement[..., k], brick_lo[k], brick_hi[k]) for k, c in enumerate(position)]
    out = np.empty_like(reference)
    for c in range(3):
        out[..., c] = map_coordinates(reference[..., c], [p[2], p[1], p[0]], order=1, mode="nearest")
    return out



for s in (1, 2, 4):
    rows = {}
    for t in range(s, K - s, 2 * s):
        lo, hi, f = frames[t - s], frames[t + s], frames[t]
        residuals = {"copy": f - lo, "mean": f - 0.5 * (lo + hi), "space": space(f)}
        for alpha in (0.5, 1.0):
            step = alpha * s * voxels_per_frame * 0.5 * (lo + hi)
            back, ahead = sample_along(lo, -step), sample_along(hi, step)
            residuals[f"warp_copy{alpha}"] = f - back
            residuals[f"warp{alpha}"] = f - 0.5 * (back + ahead)
        for name in [n for n in residuals if n != "space"]:
            residuals["space_" + name] = space(residuals[name])
        for name, r in residuals.items():
            rows.setdefault(name, []).append((np.sqrt((r ** 2).mean()), entropy_with_bins(r)))
    print(f"s = {s}")
    for name, values in rows.items():
        print(f"  {name:18s} rms {np.mean([v[0] for v in values]):.3g}  entropy {np.mean([v[1] for v in values]):.2f}")
