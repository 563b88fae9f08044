#!/usr/bin/env python3
"""The most a coarse stored motion field could give: one shift per 16^3 brick, chosen with the
original frames in hand (an oracle, its side information free).

    brick_motion.py LOOP.npy [TOLERANCE]      (needs numpy)

For frames t predicted from t - s and t + s (s = 1, 2; the first eight of each), each brick's
prediction is (F[t-s] shifted by d + F[t+s] shifted by -d) / 2, with the integer d (|d| <= 3 voxels
per axis) of least squared error. Printed: the order-0 entropy (bins of 2e, as flow_residuals.py)
of the residual after the same spatial stand-in, for space alone, the plain mean and the oracle.
"""
import itertools
import sys

import numpy as np

from residuals import entropy, space

BRICK = 16

frames = np.load(sys.argv[1]).astype(np.float32)
tolerance = float(sys.argv[2]) if len(sys.argv) > 2 else 0.01
K, nz, ny, nx, _ = frames.shape
e = tolerance * np.sqrt((frames ** 2).sum(-1)).max() / np.sqrt(3)
def entropy_with_bins(residual):
    return entropy(residual, e)


shifts = list(itertools.product(range(-3, 4), repeat=3))



for s in (1, 2):
    results = {"space": [], "mean": [], "oracle": []}
    for t in list(range(s, K - s, 2 * s))[:8]:
        lo, hi, f = frames[t - s], frames[t + s], frames[t]
        shifted = {d: 0.5 * (np.roll(lo, d, (0, 1, 2)) + np.roll(hi, tuple(-c for c in d), (0, 1, 2))) for d in shifts}
        prediction = np.empty_like(f)
        for z0, y0, x0 in itertools.product(range(0, nz, BRICK), range(0, ny, BRICK), range(0, nx, BRICK)):
            brick = (slice(z0, z0 + BRICK), slice(y0, y0 + BRICK), slice(x0, x0 + BRICK))
            best = min(shifts, key=lambda d: float(((f[brick] - shifted[d][brick]) ** 2).sum()))
            prediction[brick] = shifted[best][brick]
        results["space"].append(entropy_with_bins(space(f)))
        results["mean"].append(entropy_with_bins(space(f - 0.5 * (lo + hi))))
        results["oracle"].append(entropy_with_bins(space(f - prediction)))
    print(f"s = {s}: " + ", ".join(f"{name} {np.mean(v):.3f}" for name, v in results.items()) + " bits a value")
