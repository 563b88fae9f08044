"""Type stubs of loopfield's extension module (bindings/src/: module.cpp and the files it gathers)."""
import os
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class Error(ValueError): ...
class Cancelled(Error): ...
class CoverageWarning(UserWarning): ...

# Arrays: a floating dtype; float32 is used as is (copied only when not C-contiguous), float16 and
# float64 are converted to float32 with a copy; integer, bool and complex arrays raise TypeError.
# A list or tuple of numbers is read as floats.
ArrayLike = npt.ArrayLike
# An input: frames (F, nz, ny, nx, 3), or a path to any input load_frames() reads.
Input = Union[npt.ArrayLike, str, os.PathLike]
# progress(done, total): on the calling thread with the GIL held, after each output frame (bake,
# bake_frames) or input frame read (plan); None or False goes on, a true value cancels
# (loopfield.Cancelled is raised), an exception stops the work and is raised again.
Progress = Callable[[int, int], Optional[bool]]

class Metrics:
    seam_ratio: float
    worst_step: int
    voxel_peak_ratio: float
    energy_retention: float
    fluctuation_retention: float
    fluctuation_retention_worst: float
    divergence_ratio: float
    input_step_rms_median: float
    seam_excess: float
    step_prominence: float
    detail: float
    high_k: float
    input_step_rms_max: float
    divergence_interior_ratio: float
    divergence_faces_ratio: float
    def as_dict(self) -> dict: ...
    def __repr__(self) -> str: ...

class FramePlayer:
    def frame(self, k: int, dtype: npt.DTypeLike = ...) -> np.ndarray: ...
    @property
    def kept_bytes(self) -> int: ...

class Field:
    @property
    def frame_count(self) -> int: ...
    def __len__(self) -> int: ...
    @property
    def fps(self) -> float: ...
    @property
    def dims(self) -> Tuple[int, int, int]: ...
    @property
    def origin(self) -> Tuple[float, float, float]: ...
    @property
    def voxel_size(self) -> float: ...
    @property
    def bounds(self) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]: ...
    @property
    def codec(self) -> str: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def max_speed(self) -> float: ...
    @property
    def max_rel_error(self) -> float: ...
    @property
    def rms_rel_error(self) -> float: ...
    @property
    def byte_size(self) -> int: ...
    @property
    def compression_ratio(self) -> float: ...
    @property
    def border(self) -> str: ...
    @property
    def provenance(self) -> str: ...
    def sample(self, t: float, points: ArrayLike) -> npt.NDArray[np.float32]: ...
    def frame(self, k: int, dtype: npt.DTypeLike = ...) -> np.ndarray: ...
    def frames(self) -> npt.NDArray[np.float32]: ...
    def player(self) -> FramePlayer: ...
    def save(self, path: Union[str, os.PathLike]) -> None: ...
    def export_frames(
        self, format: str, directory: Union[str, os.PathLike], *, name: str = ...,
        resample: Optional[Tuple[int, int, int]] = None,
    ) -> List[str]: ...
    def to_bytes(self) -> bytes: ...
    def __repr__(self) -> str: ...

def bake(
    frames: Input,
    *,
    loop: Union[int, Tuple[int, int]] = ...,
    schedule: str = ...,
    flowline: Union[ArrayLike, str, None] = None,
    blocks: int = ...,
    block_size: int = ...,
    overlap: str = ...,
    fill: str = ...,
    seam_blend: int = ...,
    keep_variance: bool = ...,
    project: bool = ...,
    project_faces: str = ...,
    phase: str = ...,
    placement: str = ...,
    start: Union[int, str] = ...,
    blend: int = ...,
    step: Optional[float] = None,
    threads: int = ...,
    origin: Sequence[float] = ...,
    voxel_size: float = ...,
    fps: float = ...,
    velocity_unit: str = ...,
    mantaflow_time_scale: float = ...,
    codec: str = ...,
    tolerance: float = ...,
    brick: int = ...,
    frames_per_group: int = ...,
    zstd_level: int = ...,
    progress: Optional[Progress] = None,
    border: str = ...,
    channels: Union[List[str], Tuple[str, ...]] = ...,
    vdb_out: Union[str, os.PathLike, None] = None,
) -> Field: ...
def plan(
    frames: Input,
    *,
    loop: Union[int, Tuple[int, int]] = ...,
    schedule: str = ...,
    flowline: Union[ArrayLike, str, None] = None,
    blocks: int = ...,
    block_size: int = ...,
    overlap: str = ...,
    fill: str = ...,
    seam_blend: int = ...,
    keep_variance: bool = ...,
    project: bool = ...,
    project_faces: str = ...,
    phase: str = ...,
    placement: str = ...,
    start: Union[int, str] = ...,
    blend: int = ...,
    step: Optional[float] = None,
    threads: int = ...,
    origin: Sequence[float] = ...,
    voxel_size: float = ...,
    fps: float = ...,
    velocity_unit: str = ...,
    mantaflow_time_scale: float = ...,
    codec: str = ...,
    tolerance: float = ...,
    brick: int = ...,
    frames_per_group: int = ...,
    zstd_level: int = ...,
    progress: Optional[Progress] = None,
    border: str = ...,
    channels: Union[List[str], Tuple[str, ...]] = ...,
    vdb_out: Union[str, os.PathLike, None] = None,
) -> Dict[str, Any]: ...
def bake_frames(
    frames: Input,
    *,
    loop: Union[int, Tuple[int, int]] = ...,
    schedule: str = ...,
    flowline: Union[ArrayLike, str, None] = None,
    blocks: int = ...,
    block_size: int = ...,
    overlap: str = ...,
    fill: str = ...,
    seam_blend: int = ...,
    keep_variance: bool = ...,
    project: bool = ...,
    project_faces: str = ...,
    phase: str = ...,
    placement: str = ...,
    start: Union[int, str] = ...,
    blend: int = ...,
    step: Optional[float] = None,
    threads: int = ...,
    origin: Sequence[float] = ...,
    voxel_size: float = ...,
    fps: float = ...,
    velocity_unit: str = ...,
    mantaflow_time_scale: float = ...,
    progress: Optional[Progress] = None,
) -> npt.NDArray[np.float32]: ...
def encode(
    frames: ArrayLike,
    *,
    origin: Sequence[float] = ...,
    voxel_size: float = ...,
    fps: float = ...,
    codec: str = ...,
    tolerance: float = ...,
    brick: int = ...,
    frames_per_group: int = ...,
    threads: int = ...,
    zstd_level: int = ...,
    border: str = ...,
) -> Field: ...
def load_frames(
    path: Union[str, os.PathLike],
    *,
    format: Optional[str] = None,
    origin: Sequence[float] = ...,
    voxel_size: float = ...,
    fps: Optional[float] = None,
    tiles_x: int = 0,
    slices: int = 0,
    grid: str = "",
    fill_gaps: bool = False,
    domain: str = "auto",
    velocity_unit: str = "auto",
    mantaflow_time_scale: float = 1.0,
) -> Tuple[npt.NDArray[np.float32], Dict[str, Any]]: ...
def open(source: Union[str, os.PathLike, bytes, bytearray, memoryview], *, border: str = ...) -> Field: ...
def metrics(
    loop: Union[Field, ArrayLike],
    input: ArrayLike,
    *,
    origin: Optional[Sequence[float]] = None,
    voxel_size: Optional[float] = None,
    start: int = ...,
    count: int = 0,
    periodic: bool = True,
) -> Metrics: ...
def flame(
    loop: Union[Field, ArrayLike],
    *,
    input: Optional[ArrayLike] = None,
    origin: Optional[Sequence[float]] = None,
    voxel_size: Optional[float] = None,
    fps: Optional[float] = None,
    start: int = 0,
    periods: int = 3,
    emitter: Optional[Sequence[float]] = None,
    emitter_radius: float = 0.0,
    emitter_height: float = 0.0,
    cooling: float = ...,
    smoke_fade: float = ...,
    exposure: float = ...,
    smoke_opacity: float = ...,
    axis: str = "y",
    min_height: int = 256,
    threads: int = 0,
) -> Dict[str, Any]: ...
def list_vdb_grids(path: Union[str, os.PathLike]) -> List[Dict[str, Any]]: ...
def load_channel(
    path: Union[str, os.PathLike], name: str, *, grid: str = "", fill_gaps: bool = ..., domain: str = ...
) -> npt.NDArray[np.float32]: ...
