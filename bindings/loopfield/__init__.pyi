from ._loopfield import Cancelled as Cancelled, Error as Error, Field as Field, Metrics as Metrics
from ._loopfield import __version__ as __version__, bake as bake, bake_frames as bake_frames, encode as encode
from ._loopfield import load_frames as load_frames, metrics as metrics, open as open
from typing import Optional

def capi_library_path() -> Optional[str]: ...
