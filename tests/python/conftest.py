"""pytest fixtures for the C ABI (ctypes) and the module; the test data lives in lf_testdata."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))
import lf_ctypes  # noqa: E402
from lf_testdata import REPO, make_frames  # noqa: E402

# The module from a build tree configured with -DLOOPFIELD_BUILD_PYTHON=ON, when it is not installed.
try:
    import loopfield  # noqa: F401
except ImportError:
    _built = os.path.join(os.path.abspath(os.environ.get("LOOPFIELD_BUILD_DIR", os.path.join(REPO, "build"))), "python")
    if os.path.isdir(os.path.join(_built, "loopfield")):
        sys.path.insert(0, _built)


@pytest.fixture(scope="session")
def lib():
    return lf_ctypes.declare(lf_ctypes.load_library())


@pytest.fixture(scope="session")
def hv():
    return lf_ctypes.header_version()


@pytest.fixture(scope="session")
def frames():
    return make_frames()
