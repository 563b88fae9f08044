"""loopfield's C ABI through ctypes, declared the way an engine's FFI declares it:
the library loaded by name, every function with its argument and result types, and
the structs with the C field order (capi/include/loopfield.h)."""
import ctypes
import ctypes.util
import os
import re

c_int32, c_uint32, c_uint64, c_double, c_float, c_void_p = (
    ctypes.c_int32, ctypes.c_uint32, ctypes.c_uint64, ctypes.c_double, ctypes.c_float, ctypes.c_void_p)
P = ctypes.POINTER

LF_OK = 0
RESULTS = ["LF_OK", "LF_ERROR_NULL_POINTER", "LF_ERROR_INVALID_ARGUMENT", "LF_ERROR_STRUCT_SIZE",
           "LF_ERROR_VERSION_MISMATCH", "LF_ERROR_BUFFER_TOO_SMALL", "LF_ERROR_OUT_OF_RANGE", "LF_ERROR_IO",
           "LF_ERROR_INVALID_ASSET", "LF_ERROR_INVALID_INPUT", "LF_ERROR_CANCELLED", "LF_ERROR_CALLBACK",
           "LF_ERROR_OUT_OF_MEMORY", "LF_ERROR_INTERNAL"]
globals().update({name: value for value, name in enumerate(RESULTS)})

LF_BUFFER_COPY, LF_BUFFER_BORROW = 0, 1
LF_SCHEDULE_SIMPLE, LF_SCHEDULE_CROSSFADE, LF_SCHEDULE_STAGGERED = 0, 1, 2
LF_FILL_ZERO, LF_FILL_SIMPLE, LF_FILL_NEAREST, LF_FILL_BLEND = 0, 1, 2, 3
LF_OVERLAP_AVERAGE, LF_OVERLAP_SMOOTH = 0, 1
LF_PHASE_LINEAR, LF_PHASE_FLOW = 0, 1
LF_PLACEMENT_UNIFORM, LF_PLACEMENT_ADAPTIVE = 0, 1
LF_STEP_FIT, LF_SEAM_BLEND_DEFAULT = -1.0, -1
CODECS = ["raw", "half", "quant8", "quant16", "zfp3d", "zfp4d", "pred"]
LF_BORDER_CLAMP, LF_BORDER_ZERO = 0, 1


def make_version(major, minor, patch):
    return (major << 22) | (minor << 12) | patch


class Grid(ctypes.Structure):
    _fields_ = [("dims", c_int32 * 3), ("origin", c_double * 3), ("voxel_size", c_double)]


class InputOptions(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("origin", c_double * 3), ("voxel_size", c_double), ("fps", c_double),
                ("format", ctypes.c_char_p), ("exr_tiles_x", c_int32), ("exr_slices", c_int32)]


PROGRESS_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, c_int32, c_int32)
LOAD_FRAME_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, c_int32, P(c_float), c_uint64)


class BakeOptions(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("schedule", c_int32), ("loop", c_int32), ("start", c_int32),
                ("blend", c_int32), ("step", c_double), ("flowline", P(c_double)), ("flowline_count", c_int32),
                ("blocks", c_int32), ("block_size", c_int32), ("fill", c_int32), ("threads", c_int32),
                ("progress", PROGRESS_FN), ("user_data", c_void_p), ("overlap", c_int32), ("seam_blend", c_int32),
                ("keep_variance", c_int32), ("project", c_int32), ("phase", c_int32), ("placement", c_int32),
                ("search_start", c_int32), ("loop_min", c_int32), ("loop_max", c_int32), ("flowline_auto", c_int32)]


class EncodeOptions(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("codec", c_int32), ("tolerance", c_double), ("brick", c_int32),
                ("frames_per_group", c_int32), ("threads", c_int32), ("zstd_level", c_int32)]


class BakePlanInfo(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("loop", c_int32), ("required_frames", c_int32), ("block_count", c_int32),
                ("uncovered_voxels", c_uint64), ("cover_groups", c_uint64), ("start", c_int32), ("step", c_double)]


class Metrics(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("seam_ratio", c_double), ("worst_step", c_int32),
                ("voxel_peak_ratio", c_double), ("energy_retention", c_double),
                ("fluctuation_retention", c_double), ("fluctuation_retention_worst", c_double),
                ("divergence_ratio", c_double), ("input_step_rms_median", c_double),
                ("seam_excess", c_double), ("step_prominence", c_double), ("detail", c_double),
                ("high_k", c_double), ("input_step_rms_max", c_double),
                ("divergence_interior_ratio", c_double), ("divergence_faces_ratio", c_double)]


class FieldOptions(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("border", c_int32), ("cache_bytes", c_uint64), ("verify", c_int32), ("map", c_int32),
                ("decode_threads", c_int32)]


class FieldInfo(ctypes.Structure):
    _fields_ = [("size", c_uint32), ("frame_count", c_int32), ("fps", c_double), ("grid", Grid),
                ("bounds_min", c_double * 3), ("bounds_max", c_double * 3), ("codec", c_int32),
                ("tolerance", c_double), ("max_speed", c_double), ("max_rel_error", c_double),
                ("asset_bytes", c_uint64), ("dense_bytes", c_uint64), ("border", c_int32)]


Seq = c_void_p    # lf_sequence
Fld = c_void_p    # lf_field
R = c_int32       # lf_result
FP = P(c_float)

SIGNATURES = {
    "lf_version": (c_uint32, []),
    "lf_result_string": (ctypes.c_char_p, [c_int32]),
    "lf_last_error": (ctypes.c_char_p, []),
    "lf_input_options_default": (R, [P(InputOptions)]),
    "lf_sequence_open": (R, [c_uint32, ctypes.c_char_p, P(InputOptions), P(Seq)]),
    "lf_sequence_from_memory": (R, [c_uint32, P(Grid), c_double, FP, c_uint64, c_int32, c_int32, P(Seq)]),
    "lf_sequence_from_callback": (R, [c_uint32, P(Grid), c_double, c_int32, LOAD_FRAME_FN, c_void_p, P(Seq)]),
    "lf_sequence_from_field": (R, [Fld, P(Seq)]),
    "lf_sequence_get_grid": (R, [Seq, P(Grid)]),
    "lf_sequence_get_fps": (R, [Seq, P(c_double)]),
    "lf_sequence_get_frame_count": (R, [Seq, P(c_int32)]),
    "lf_sequence_read_frame": (R, [Seq, c_int32, FP, c_uint64]),
    "lf_sequence_save": (R, [Seq, ctypes.c_char_p]),
    "lf_sequence_release": (R, [Seq]),
    "lf_bake_options_default": (R, [P(BakeOptions)]),
    "lf_encode_options_default": (R, [P(EncodeOptions)]),
    "lf_bake_plan": (R, [Seq, P(BakeOptions), P(BakePlanInfo)]),
    "lf_bake": (R, [Seq, P(BakeOptions), P(EncodeOptions), P(Fld)]),
    "lf_bake_to_sequence": (R, [Seq, P(BakeOptions), P(Seq)]),
    "lf_encode": (R, [Seq, P(EncodeOptions), P(Fld)]),
    "lf_measure_loop": (R, [Seq, Seq, c_int32, c_int32, c_int32, P(Metrics)]),
    "lf_field_options_default": (R, [P(FieldOptions)]),
    "lf_field_open": (R, [c_uint32, ctypes.c_char_p, P(FieldOptions), P(Fld)]),
    "lf_field_open_memory": (R, [c_uint32, c_void_p, c_uint64, c_int32, P(FieldOptions), P(Fld)]),
    "lf_field_save": (R, [Fld, ctypes.c_char_p]),
    "lf_field_get_asset": (R, [Fld, P(c_void_p), P(c_uint64)]),
    "lf_field_get_info": (R, [Fld, P(FieldInfo)]),
    "lf_field_get_provenance": (R, [Fld, P(ctypes.c_char_p)]),
    "lf_sample": (R, [Fld, c_double, FP, FP]),
    "lf_sample_batch": (R, [Fld, c_double, FP, c_uint64, FP]),
    "lf_field_decode_frame": (R, [Fld, c_int32, FP, c_uint64]),
    "lf_field_decode_frame_half": (R, [Fld, c_int32, P(ctypes.c_uint16), c_uint64]),
    "lf_field_retain": (R, [Fld]),
    "lf_field_release": (R, [Fld]),
}


def load_library():
    """libloopfield_bake (these tests bake through the C ABI), by name as a tool does (the
    loader's search path: LD_LIBRARY_PATH on Linux); else LOOPFIELD_CAPI_LIBRARY (a path); else
    the build tree named by LOOPFIELD_BUILD_DIR; else the copy installed beside the Python
    package (pip install .)."""
    candidates = ["libloopfield_bake.so", "libloopfield_bake.dylib", "loopfield_bake.dll"]
    if os.environ.get("LOOPFIELD_CAPI_LIBRARY"):
        candidates.insert(0, os.environ["LOOPFIELD_CAPI_LIBRARY"])
    if os.environ.get("LOOPFIELD_BUILD_DIR"):
        candidates.append(os.path.join(os.path.abspath(os.environ["LOOPFIELD_BUILD_DIR"]), "capi", "libloopfield_bake.so"))
    errors = []
    for name in candidates:
        try:
            return ctypes.CDLL(name)
        except OSError as e:
            errors.append(str(e))
    try:
        import loopfield
        path = loopfield.capi_library_path(bake=True)
        if path:
            return ctypes.CDLL(path)
    except ImportError:
        pass
    raise OSError("cannot load the loopfield C library: " + "; ".join(errors))


def declare(lib):
    for name, (restype, argtypes) in SIGNATURES.items():
        fn = getattr(lib, name)
        fn.restype = restype
        fn.argtypes = argtypes
    return lib


HEADER = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "capi", "include", "loopfield.h")


def header_version_parts():
    """(major, minor, patch): LF_VERSION_* of the header this binding declares (capi/include/loopfield.h)."""
    with open(HEADER) as f:
        text = f.read()
    return tuple(int(re.search(rf"^#define LF_VERSION_{k} (\d+)", text, re.M).group(1))
                 for k in ("MAJOR", "MINOR", "PATCH"))


def header_version():
    """LF_HEADER_VERSION: the version this binding was written against, the header's."""
    return make_version(*header_version_parts())


def float_ptr(array):
    return array.ctypes.data_as(FP)
