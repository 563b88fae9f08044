from ._loopfield import Cancelled as Cancelled, CoverageWarning as CoverageWarning, Error as Error
from ._loopfield import Field as Field, FramePlayer as FramePlayer, Metrics as Metrics, __version__ as __version__
from ._loopfield import bake as bake, bake_frames as bake_frames, encode as encode, flame as flame, plan as plan
from ._loopfield import load_frames as load_frames, metrics as metrics, open as open
from typing import Optional

def capi_library_path(bake: bool = False) -> Optional[str]: ...
