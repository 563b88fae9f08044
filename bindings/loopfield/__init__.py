"""loopfield: seamlessly looping 3D velocity fields.

Bakes a finite sequence of velocity frames (F, nz, ny, nx, 3) into a loop of K frames
by the staggered flow-line method (Tani et al.), compresses it, and samples it at any
time t (frames, taken modulo K) and world point::

    import loopfield
    frames, grid = loopfield.load_frames("frames.npy", voxel_size=0.02)
    print(loopfield.plan(frames, **grid, loop=60, flowline="auto", block_size=0)["coverage"])
    field = loopfield.bake(frames, **grid, loop=60, flowline="auto", block_size=0)
    v = field.sample(12.5, points)          # points (..., 3) -> velocities (..., 3)
    field.save("plume.lfld")
    same = loopfield.open("plume.lfld")
    print(loopfield.metrics(field, frames, count=109))

The README's section "From Python" shows every function; each function's docstring gives
its arguments, the dtype rule for arrays and the progress callback's contract.
"""
import os as _os

from ._loopfield import (  # noqa: F401
    Cancelled,
    CoverageWarning,
    Error,
    Field,
    FramePlayer,
    Metrics,
    __version__,
    bake,
    bake_frames,
    encode,
    flame,
    load_frames,
    metrics,
    open,
    plan,
)

try:  # built with OpenVDB: what a VDB cache holds
    from ._loopfield import list_vdb_grids, load_channel  # noqa: F401
except ImportError:
    pass

__all__ = ["Cancelled", "CoverageWarning", "Error", "Field", "FramePlayer", "Metrics", "__version__", "bake", "bake_frames",
           "encode", "flame", "load_frames", "metrics", "open", "plan", "capi_library_path"]
if "list_vdb_grids" in globals():
    __all__ += ["list_vdb_grids", "load_channel"]


def capi_library_path(bake=False):
    """Path of a C ABI shared library installed beside this package (for ctypes/cffi), or None:
    the runtime (libloopfield: open, sample, decode), or with bake=True libloopfield_bake (the
    runtime and loopfield_bake.h: input files, bake, encode, metrics). None in a build tree,
    where the libraries are not beside the package."""
    if not isinstance(bake, bool):
        raise TypeError("bake: expected True or False, got %s" % type(bake).__name__)
    here = _os.path.dirname(__file__)
    stem = "loopfield_bake" if bake else "loopfield"
    for name in ("lib" + stem + ".so", "lib" + stem + ".dylib", stem + ".dll"):
        path = _os.path.join(here, name)
        if _os.path.exists(path):
            return path
    return None
