"""Shared helpers of tests/faults: the tools under test, small inputs written with the standard
library alone (no NumPy), and runs of the CLI with a full disk or a signal.

The tools come from the environment, as tests/faults/CMakeLists.txt sets it:
  LOOPFIELD_CLI           the loopfield CLI (else build/samples/cli/loopfield)
  LOOPFIELD_CAPI_LIBRARY  libloopfield_bake (the C ABI through ctypes; tests/python/lf_ctypes.py)
  LOOPFIELD_PYTHON_DIR    where the built `loopfield` package is, when the module is built
  LOOPFIELD_FAULTS_TMP    a scratch directory (else the system's temporary directory)
"""
import ctypes
import math
import os
import resource
import signal
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.abspath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))
import lf_ctypes  # noqa: E402  (the C ABI's ctypes declarations)


def cli_path():
    # Absolute: the tests run the tool from scratch directories, and LOOPFIELD_CLI may be relative
    # to where pytest started (scripts/test.sh passes build/samples/cli/loopfield).
    return os.path.abspath(os.environ.get("LOOPFIELD_CLI") or os.path.join(REPO, "build", "samples", "cli", "loopfield"))


def scratch_root():
    root = os.environ.get("LOOPFIELD_FAULTS_TMP") or tempfile.gettempdir()
    os.makedirs(root, exist_ok=True)
    return root


# ---------------------------------------------------------------- inputs

def npy_bytes(shape, values=None, descr="<f4", fortran=False, header_text=None, version=(1, 0), data=None):
    """An .npy file's bytes: NPY 1.0 header (padded to 64 bytes) and the values packed as `descr`."""
    if header_text is None:
        dims = ", ".join(str(s) for s in shape) + ("," if len(shape) == 1 else "")
        header_text = "{'descr': '%s', 'fortran_order': %s, 'shape': (%s), }" % (descr, fortran, dims)
    length_bytes = 2 if version[0] == 1 else 4
    unpadded = 6 + 2 + length_bytes + len(header_text) + 1
    header = header_text + " " * ((64 - unpadded % 64) % 64) + "\n"
    length = struct.pack("<H" if length_bytes == 2 else "<I", len(header))
    if data is None:
        values = values if values is not None else []
        code = {"<f4": "<%df", ">f4": ">%df", "<f8": "<%dd", "<i4": "<%di", "<f2": "<%de"}.get(descr, "<%df")
        data = struct.pack(code % len(values), *values)
    return b"\x93NUMPY" + bytes(version) + length + header.encode("latin1") + data


def flow_values(frames, n, phase=0.0):
    """(frames, n, n, n, 3) velocities of a smooth flow up z that changes with time, x fastest."""
    out = []
    for t in range(frames):
        for z in range(n):
            for y in range(n):
                for x in range(n):
                    out += [math.sin(0.3 * x + 0.2 * t + phase), math.cos(0.25 * y + 0.1 * t),
                            1.0 + 0.3 * math.sin(0.2 * z + 0.15 * t)]
    return out


def write(path, data):
    with open(path, "wb") as f:
        f.write(data)
    return path


def write_flow_npy(path, frames=24, n=8):
    return write(path, npy_bytes((frames, n, n, n, 3), flow_values(frames, n)))


# ---------------------------------------------------------------- running the CLI

def run_cli(args, cwd=None, timeout=120, preexec_fn=None, env=None):
    return subprocess.run([cli_path()] + [str(a) for a in args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, preexec_fn=preexec_fn, env=env)


def file_size_limit(limit):
    """preexec_fn of a child whose files cannot grow past `limit` bytes: a full disk without root
    (RLIMIT_FSIZE; with SIGXFSZ ignored a write past it fails with EFBIG instead of ending the child)."""
    def set_limit():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


def temp_names(directory):
    """Names a writer may leave beside its target: '<name>.tmp-...'."""
    found = []
    for root, _, files in os.walk(directory):
        found += [os.path.join(root, f) for f in files if ".tmp-" in f]
    return found


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


# ---------------------------------------------------------------- the C ABI through ctypes

class FieldOptions(ctypes.Structure):
    """lf_field_options of this header."""
    _fields_ = [("size", ctypes.c_uint32), ("border", ctypes.c_int32), ("cache_bytes", ctypes.c_uint64),
                ("verify", ctypes.c_int32), ("map", ctypes.c_int32), ("decode_threads", ctypes.c_int32)]


_lib = None


def capi():
    """libloopfield_bake, declared; lf_field_options_default and lf_field_open take this header's struct."""
    global _lib
    if _lib is None:
        lib = lf_ctypes.declare(lf_ctypes.load_library())
        P = ctypes.POINTER
        lib.lf_field_options_default.argtypes = [P(FieldOptions)]
        lib.lf_field_open.argtypes = [ctypes.c_uint32, ctypes.c_char_p, P(FieldOptions), P(lf_ctypes.Fld)]
        lib.lf_field_open_memory.argtypes = [ctypes.c_uint32, ctypes.c_void_p, ctypes.c_uint64, ctypes.c_int32,
                                             P(FieldOptions), P(lf_ctypes.Fld)]
        _lib = lib
    return _lib


def result_name(code):
    return lf_ctypes.RESULTS[code] if 0 <= code < len(lf_ctypes.RESULTS) else "LF_ERROR_UNKNOWN(%d)" % code


def last_error():
    return capi().lf_last_error().decode("utf-8", "replace")


def field_options(verify=0, map_file=0):
    o = FieldOptions(size=ctypes.sizeof(FieldOptions))
    lib = capi()
    assert lib.lf_field_options_default(ctypes.byref(o)) == 0
    o.verify, o.map = verify, map_file
    return o


def python_module():
    """The built `loopfield` module, or None (with the reason) when it is not built here."""
    where = os.environ.get("LOOPFIELD_PYTHON_DIR")
    if where and where not in sys.path:
        sys.path.insert(0, where)
    try:
        import loopfield
        return loopfield, ""
    except ImportError as e:
        return None, "the Python module is not built in this build (-DLOOPFIELD_BUILD_PYTHON=ON): %s" % e
