"""loopfield: seamlessly looping 3D velocity fields.

Bakes a finite sequence of velocity frames (F, nz, ny, nx, 3) into a loop of K frames
by the staggered flow-line method (Tani et al.), compresses it, and samples it at any
time t (frames, taken modulo K) and world point::

    import numpy as np, loopfield
    field = loopfield.bake(frames, loop=60, flowline=[[0, 0, 0], [0, 0, 5]], blocks=50, block_size=16)
    v = field.sample(12.5, points)          # points (..., 3) -> velocities (..., 3)
    field.save("plume.lfld")
    same = loopfield.open("plume.lfld")
    print(loopfield.metrics(field, frames, count=109))
"""
import os as _os

from ._loopfield import (  # noqa: F401
    Cancelled,
    Error,
    Field,
    Metrics,
    __version__,
    bake,
    bake_frames,
    encode,
    load_frames,
    metrics,
    open,
)

__all__ = ["Cancelled", "Error", "Field", "Metrics", "__version__", "bake", "bake_frames", "encode", "load_frames",
           "metrics", "open", "capi_library_path"]


def capi_library_path(bake=False):
    """Path of a C ABI shared library installed beside this package (for ctypes/cffi), or None:
    the runtime (libloopfield: open, sample, decode), or with bake=True libloopfield_bake (the
    runtime and loopfield_bake.h: input files, bake, encode, metrics)."""
    here = _os.path.dirname(__file__)
    stem = "loopfield_bake" if bake else "loopfield"
    for name in ("lib" + stem + ".so", "lib" + stem + ".dylib", stem + ".dll"):
        path = _os.path.join(here, name)
        if _os.path.exists(path):
            return path
    return None
