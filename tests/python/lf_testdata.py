"""Test data shared by the Python tests: a small time-varying field, its grid and bake settings."""
import os

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


# A smooth field on 12 x 10 x 16 voxels that changes with time (DESIGN.md layout).
GRID = dict(dims=(12, 10, 16), origin=(-0.6, -0.5, 0.0), voxel_size=0.1)
FLOWLINE = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 1.55]])
BAKE = dict(loop=8, blocks=4, block_size=6)  # needs 4 + 8 - 1 = 11 frames


def make_frames(count=14, dims=GRID["dims"]):
    nx, ny, nz = dims
    f = np.arange(count)[:, None, None, None]
    z = np.arange(nz)[None, :, None, None]
    y = np.arange(ny)[None, None, :, None]
    x = np.arange(nx)[None, None, None, :]
    frames = np.zeros((count, nz, ny, nx, 3), np.float32)
    frames[..., 0] = 0.5 * np.sin(0.3 * x + 0.21 * f) + 0.1 * np.cos(0.4 * z - 0.3 * f)
    frames[..., 1] = 0.5 * np.cos(0.2 * y - 0.13 * f) + 0.1 * np.sin(0.5 * x + 0.2 * f)
    frames[..., 2] = 1.0 + 0.3 * np.sin(0.25 * z + 0.17 * f) * np.cos(0.3 * y)
    return frames


def random_points(count, seed=1, margin=0.3):
    """World points over the domain and a little outside it (border handling)."""
    rng = np.random.default_rng(seed)
    lo = np.array(GRID["origin"]) - margin
    hi = np.array(GRID["origin"]) + np.array(GRID["dims"]) * GRID["voxel_size"] + margin
    return (lo + (hi - lo) * rng.random((count, 3))).astype(np.float32)
