"""The C ABI through ctypes: every call, every error path, and concurrent sampling."""
import ctypes
import json
import threading

import numpy as np
import pytest

import lf_ctypes as lf
from lf_testdata import BAKE, FLOWLINE, GRID, make_frames, random_points

ct = ctypes


def check(lib, result, expected=lf.LF_OK):
    assert result == expected, (lf.RESULTS[result] if 0 <= result < len(lf.RESULTS) else result,
                                lib.lf_last_error().decode())


def last_error(lib):
    return lib.lf_last_error().decode()


def grid_struct(dims=GRID["dims"], origin=GRID["origin"], h=GRID["voxel_size"]):
    return lf.Grid((ct.c_int32 * 3)(*dims), (ct.c_double * 3)(*origin), h)


class Handles:
    """Releases what a test made, even when it fails."""

    def __init__(self, lib):
        self.lib, self.items = lib, []

    def seq(self):
        h = lf.Seq()
        self.items.append(("s", h))
        return h

    def field(self):
        h = lf.Fld()
        self.items.append(("f", h))
        return h

    def close(self):
        for kind, h in reversed(self.items):
            if h.value:
                check(self.lib, (self.lib.lf_sequence_release if kind == "s" else self.lib.lf_field_release)(h))


@pytest.fixture
def handles(lib):
    h = Handles(lib)
    yield h
    h.close()


def sequence(lib, hv, handles, frames, mode=lf.LF_BUFFER_COPY, fps=24.0):
    s = handles.seq()
    g = grid_struct(dims=(frames.shape[3], frames.shape[2], frames.shape[1]))
    check(lib, lib.lf_sequence_from_memory(hv, ct.byref(g), fps, lf.float_ptr(frames), frames.size,
                                           frames.shape[0], mode, ct.byref(s)))
    return s


def bake_options(lib, flowline=FLOWLINE, **changes):
    """The paper's staggered loop (the tests check its frames), with `changes` on top."""
    o = lf.BakeOptions()
    check(lib, lib.lf_bake_options_default(ct.byref(o)))
    o.overlap, o.fill, o.seam_blend, o.step, o.keep_variance = lf.LF_OVERLAP_AVERAGE, lf.LF_FILL_NEAREST, 0, 1.0, 0
    line = np.ascontiguousarray(flowline, dtype=np.float64)
    o.flowline = line.ctypes.data_as(ct.POINTER(ct.c_double))
    o.flowline_count = len(line)
    o.loop, o.blocks, o.block_size = BAKE["loop"], BAKE["blocks"], BAKE["block_size"]
    for k, v in changes.items():
        setattr(o, k, v)
    o._keep = line  # the flow line's memory lives as long as the options
    return o


def encode_options(lib, codec="raw", **changes):
    e = lf.EncodeOptions()
    check(lib, lib.lf_encode_options_default(ct.byref(e)))
    e.codec = lf.CODECS.index(codec)
    e.brick, e.frames_per_group = 8, 4
    for k, v in changes.items():
        setattr(e, k, v)
    return e


def baked(lib, hv, handles, frames, codec="raw", **changes):
    s = sequence(lib, hv, handles, frames)
    f = handles.field()
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib, **changes)), ct.byref(encode_options(lib, codec)),
                           ct.byref(f)))
    return s, f


def info(lib, f):
    i = lf.FieldInfo()
    i.size = ct.sizeof(i)
    check(lib, lib.lf_field_get_info(f, ct.byref(i)))
    return i


def asset_bytes(lib, f):
    data, size = ct.c_void_p(), ct.c_uint64()
    check(lib, lib.lf_field_get_asset(f, ct.byref(data), ct.byref(size)))
    return ct.string_at(data, size.value)


def sample_batch(lib, f, t, points):
    out = np.empty_like(points)
    check(lib, lib.lf_sample_batch(f, t, lf.float_ptr(points), len(points), lf.float_ptr(out)))
    return out


# ---------------------------------------------------------------- versions and results


def test_version_and_result_names(lib, hv):
    assert lib.lf_version() == hv
    for value, name in enumerate(lf.RESULTS):
        assert lib.lf_result_string(value).decode() == name
    assert lib.lf_result_string(-3) == b"LF_ERROR_UNKNOWN"
    assert lib.lf_result_string(len(lf.RESULTS)) == b"LF_ERROR_UNKNOWN"


MAJOR, MINOR, PATCH = lf.header_version_parts()


# Another major (older or newer), or a newer minor of this major.
@pytest.mark.parametrize("version", [lf.make_version(MAJOR + 1, 0, 0), lf.make_version(MAJOR, MINOR + 1, 0),
                                     lf.make_version(MAJOR + 7, MINOR, PATCH)] +
                         ([lf.make_version(MAJOR - 1, MINOR, PATCH)] if MAJOR > 0 else []))
def test_wrong_header_version_is_refused_everywhere(lib, frames, version, tmp_path):
    g = grid_struct()
    s, f = lf.Seq(1), lf.Fld(1)
    check(lib, lib.lf_sequence_from_memory(version, ct.byref(g), 24.0, lf.float_ptr(frames), frames.size, 14, 0,
                                           ct.byref(s)), lf.LF_ERROR_VERSION_MISMATCH)
    assert not s.value and "version" in last_error(lib)
    check(lib, lib.lf_sequence_open(version, b"x.npy", None, ct.byref(s)), lf.LF_ERROR_VERSION_MISMATCH)
    cb = lf.LOAD_FRAME_FN(lambda u, i, o, n: 0)
    check(lib, lib.lf_sequence_from_callback(version, ct.byref(g), 24.0, 14, cb, None, ct.byref(s)),
          lf.LF_ERROR_VERSION_MISMATCH)
    check(lib, lib.lf_field_open(version, b"x.lfld", None, ct.byref(f)), lf.LF_ERROR_VERSION_MISMATCH)
    check(lib, lib.lf_field_open_memory(version, frames.ctypes.data, 64, 0, None, ct.byref(f)),
          lf.LF_ERROR_VERSION_MISMATCH)
    assert not f.value


def test_an_older_minor_header_is_accepted(lib, hv, handles, frames):
    older = lf.make_version(hv >> 22, 0, 0)  # same major, older minor
    s = handles.seq()
    g = grid_struct()
    check(lib, lib.lf_sequence_from_memory(older, ct.byref(g), 24.0, lf.float_ptr(frames), frames.size, 14, 0,
                                           ct.byref(s)))


def test_last_error_is_per_call_and_per_thread(lib, hv):
    f = lf.Fld()
    check(lib, lib.lf_field_open(hv, b"/nonexistent/a.lfld", None, ct.byref(f)), lf.LF_ERROR_IO)
    message = last_error(lib)
    assert message.startswith("lf_field_open: ") and "/nonexistent/a.lfld" in message
    seen = []
    t = threading.Thread(target=lambda: seen.append(lib.lf_last_error()))
    t.start()
    t.join()
    assert seen == [b""]  # another thread's message is its own
    assert last_error(lib) == message
    o = lf.BakeOptions()
    check(lib, lib.lf_bake_options_default(ct.byref(o)))
    assert last_error(lib) == ""  # a success clears it


# ---------------------------------------------------------------- null handles and pointers


def test_null_handles_and_pointers(lib, hv, handles, frames):
    g = grid_struct()
    s = sequence(lib, hv, handles, frames)
    out = np.zeros(3, np.float32)
    n = ct.c_int32()
    null = None
    calls = {
        "lf_input_options_default": (null,),
        "lf_bake_options_default": (null,),
        "lf_encode_options_default": (null,),
        "lf_field_options_default": (null,),
        "lf_sequence_open": (hv, null, null, ct.byref(lf.Seq())),
        "lf_sequence_from_memory": (hv, null, 24.0, lf.float_ptr(frames), frames.size, 14, 0, ct.byref(lf.Seq())),
        "lf_sequence_from_callback": (hv, ct.byref(g), 24.0, 14, lf.LOAD_FRAME_FN(), null, ct.byref(lf.Seq())),
        "lf_sequence_from_field": (null, ct.byref(lf.Seq())),
        "lf_sequence_get_grid": (null, ct.byref(lf.Grid())),
        "lf_sequence_get_fps": (s, null),
        "lf_sequence_get_frame_count": (null, ct.byref(n)),
        "lf_sequence_read_frame": (s, 0, null, 10**6),
        "lf_sequence_save": (s, null),
        "lf_bake_plan": (s, null, null),
        "lf_bake": (null, null, null, ct.byref(lf.Fld())),
        "lf_bake_to_sequence": (s, null, null),
        "lf_encode": (null, null, ct.byref(lf.Fld())),
        "lf_measure_loop": (s, null, 0, 0, 1, ct.byref(lf.Metrics())),
        "lf_field_open": (hv, null, null, ct.byref(lf.Fld())),
        "lf_field_open_memory": (hv, null, 100, 0, null, ct.byref(lf.Fld())),
        "lf_field_save": (null, b"x.lfld"),
        "lf_field_get_asset": (null, ct.byref(ct.c_void_p()), ct.byref(ct.c_uint64())),
        "lf_field_get_info": (null, ct.byref(lf.FieldInfo())),
        "lf_field_get_provenance": (null, ct.byref(ct.c_char_p())),
        "lf_sample": (null, 0.0, lf.float_ptr(out), lf.float_ptr(out)),
        "lf_sample_batch": (null, 0.0, lf.float_ptr(out), 1, lf.float_ptr(out)),
        "lf_field_decode_frame": (null, 0, lf.float_ptr(out), 3),
        "lf_field_decode_frame_half": (null, 0, null, 3),
        "lf_field_retain": (null,),
    }
    for name, args in calls.items():
        result = getattr(lib, name)(*args)
        assert result == lf.LF_ERROR_NULL_POINTER, (name, lf.RESULTS[result], last_error(lib))
        assert last_error(lib).startswith(name + ": ") and "NULL" in last_error(lib), (name, last_error(lib))
    # Releasing NULL is a no-op, as free(NULL).
    check(lib, lib.lf_sequence_release(None))
    check(lib, lib.lf_field_release(None))


# ---------------------------------------------------------------- struct sizes


def test_struct_sizes_are_checked(lib, hv, handles, frames):
    s, f = baked(lib, hv, handles, frames)
    o = bake_options(lib)
    p = lf.BakePlanInfo()
    p.size = ct.sizeof(p)
    for bad in (0, 4, ct.sizeof(o) - 8, ct.sizeof(o) + 8):
        o.size = bad
        check(lib, lib.lf_bake_plan(s, ct.byref(o), ct.byref(p)), lf.LF_ERROR_STRUCT_SIZE)
        assert "lf_bake_options.size is %d" % bad in last_error(lib)
    o = bake_options(lib)
    p.size = 0
    check(lib, lib.lf_bake_plan(s, ct.byref(o), ct.byref(p)), lf.LF_ERROR_STRUCT_SIZE)
    e = encode_options(lib)
    e.size = 12
    check(lib, lib.lf_bake(s, ct.byref(o), ct.byref(e), ct.byref(lf.Fld())), lf.LF_ERROR_STRUCT_SIZE)
    i = lf.FieldInfo()
    i.size = ct.sizeof(i) + 4
    check(lib, lib.lf_field_get_info(f, ct.byref(i)), lf.LF_ERROR_STRUCT_SIZE)
    m = lf.Metrics()
    m.size = 8
    check(lib, lib.lf_measure_loop(s, s, 0, 0, 1, ct.byref(m)), lf.LF_ERROR_STRUCT_SIZE)
    fo = lf.FieldOptions()
    check(lib, lib.lf_field_options_default(ct.byref(fo)))
    fo.size -= 4
    data = asset_bytes(lib, f)
    check(lib, lib.lf_field_open_memory(hv, data, len(data), 0, ct.byref(fo), ct.byref(lf.Fld())),
          lf.LF_ERROR_STRUCT_SIZE)
    io = lf.InputOptions()
    check(lib, lib.lf_input_options_default(ct.byref(io)))
    io.size = 1
    check(lib, lib.lf_sequence_open(hv, b"x.npy", ct.byref(io), ct.byref(lf.Seq())), lf.LF_ERROR_STRUCT_SIZE)


def test_defaults(lib):
    o = lf.BakeOptions()
    check(lib, lib.lf_bake_options_default(ct.byref(o)))
    assert (o.size, o.schedule, o.loop, o.start, o.blend, o.step) == (ct.sizeof(o), lf.LF_SCHEDULE_STAGGERED, 60, 0, 0,
                                                                      lf.LF_STEP_FIT)
    assert (o.blocks, o.block_size, o.fill, o.threads, o.flowline_count) == (50, 16, lf.LF_FILL_BLEND, 0, 0)
    assert (o.overlap, o.seam_blend, o.keep_variance, o.project) == (lf.LF_OVERLAP_SMOOTH, lf.LF_SEAM_BLEND_DEFAULT, 1, 0)
    e = lf.EncodeOptions()
    check(lib, lib.lf_encode_options_default(ct.byref(e)))
    assert (e.size, lf.CODECS[e.codec], e.tolerance, e.brick, e.frames_per_group) == (ct.sizeof(e), "pred", 0.005, 16, 8)
    fo = lf.FieldOptions()
    check(lib, lib.lf_field_options_default(ct.byref(fo)))
    assert (fo.size, fo.border, fo.cache_bytes) == (ct.sizeof(fo), lf.LF_BORDER_CLAMP, 64 << 20)
    io = lf.InputOptions()
    check(lib, lib.lf_input_options_default(ct.byref(io)))
    assert (io.size, tuple(io.origin), io.voxel_size, io.fps) == (ct.sizeof(io), (0.0, 0.0, 0.0), 1.0, 24.0)


# ---------------------------------------------------------------- sequences


def test_sequence_from_memory_copy_and_borrow(lib, hv, handles, frames):
    for mode in (lf.LF_BUFFER_COPY, lf.LF_BUFFER_BORROW):
        s = sequence(lib, hv, handles, frames, mode, fps=30.0)
        g, fps, n = lf.Grid(), ct.c_double(), ct.c_int32()
        check(lib, lib.lf_sequence_get_grid(s, ct.byref(g)))
        check(lib, lib.lf_sequence_get_fps(s, ct.byref(fps)))
        check(lib, lib.lf_sequence_get_frame_count(s, ct.byref(n)))
        assert tuple(g.dims) == GRID["dims"] and tuple(g.origin) == GRID["origin"] and g.voxel_size == 0.1
        assert fps.value == 30.0 and n.value == 14
        out = np.empty(frames[0].size, np.float32)
        check(lib, lib.lf_sequence_read_frame(s, 13, lf.float_ptr(out), out.size))
        assert np.array_equal(out, frames[13].ravel())
        check(lib, lib.lf_sequence_read_frame(s, 14, lf.float_ptr(out), out.size), lf.LF_ERROR_OUT_OF_RANGE)
        check(lib, lib.lf_sequence_read_frame(s, -1, lf.float_ptr(out), out.size), lf.LF_ERROR_OUT_OF_RANGE)
        check(lib, lib.lf_sequence_read_frame(s, 0, lf.float_ptr(out), out.size - 1), lf.LF_ERROR_BUFFER_TOO_SMALL)


def test_sequence_from_memory_refusals(lib, hv, frames):
    s = lf.Seq()
    g = grid_struct()
    args = lambda **k: dict(dict(grid=ct.byref(g), fps=24.0, data=lf.float_ptr(frames), count=frames.size, frames=14,
                                 mode=0), **k)

    def call(**k):
        a = args(**k)
        return lib.lf_sequence_from_memory(hv, a["grid"], a["fps"], a["data"], a["count"], a["frames"], a["mode"],
                                           ct.byref(s))
    check(lib, call(count=frames.size - 1), lf.LF_ERROR_BUFFER_TOO_SMALL)
    assert "need %d" % frames.size in last_error(lib)
    check(lib, call(frames=0), lf.LF_ERROR_INVALID_ARGUMENT)
    check(lib, call(mode=2), lf.LF_ERROR_INVALID_ARGUMENT)
    for fps in (0.0, -1.0, float("nan"), float("inf")):
        check(lib, call(fps=fps), lf.LF_ERROR_INVALID_ARGUMENT)
    for dims in ((0, 10, 16), (12, -1, 16)):
        bad = grid_struct(dims=dims)
        check(lib, call(grid=ct.byref(bad)), lf.LF_ERROR_INVALID_ARGUMENT)
    bad = grid_struct(h=0.0)
    check(lib, call(grid=ct.byref(bad)), lf.LF_ERROR_INVALID_ARGUMENT)
    nan = frames.copy()
    nan[3, 2, 1, 0, 1] = np.nan
    check(lib, call(data=lf.float_ptr(nan)), lf.LF_ERROR_INVALID_INPUT)
    assert "frame 3" in last_error(lib)
    assert not s.value


def test_sequence_files(lib, hv, handles, frames, tmp_path):
    s = sequence(lib, hv, handles, frames)
    path = str(tmp_path / "frames.npy").encode()
    check(lib, lib.lf_sequence_save(s, path))
    assert np.array_equal(np.load(path.decode()), frames)
    io = lf.InputOptions()
    check(lib, lib.lf_input_options_default(ct.byref(io)))
    io.origin = (ct.c_double * 3)(*GRID["origin"])
    io.voxel_size, io.fps = 0.1, 12.0
    back = handles.seq()
    check(lib, lib.lf_sequence_open(hv, path, ct.byref(io), ct.byref(back)))
    g, fps = lf.Grid(), ct.c_double()
    check(lib, lib.lf_sequence_get_grid(back, ct.byref(g)))
    check(lib, lib.lf_sequence_get_fps(back, ct.byref(fps)))
    assert tuple(g.dims) == GRID["dims"] and tuple(g.origin) == GRID["origin"] and fps.value == 12.0
    check(lib, lib.lf_sequence_open(hv, str(tmp_path / "missing.npy").encode(), None, ct.byref(lf.Seq())),
          lf.LF_ERROR_IO)
    (tmp_path / "bad.npy").write_bytes(b"\x93NUMPY garbage")
    check(lib, lib.lf_sequence_open(hv, str(tmp_path / "bad.npy").encode(), None, ct.byref(lf.Seq())),
          lf.LF_ERROR_INVALID_INPUT)
    assert "bad.npy" in last_error(lib)
    (tmp_path / "frames.xyz").write_bytes(b"0")
    check(lib, lib.lf_sequence_open(hv, str(tmp_path / "frames.xyz").encode(), None, ct.byref(lf.Seq())),
          lf.LF_ERROR_INVALID_INPUT)
    check(lib, lib.lf_sequence_save(s, str(tmp_path / "no" / "dir.npy").encode()), lf.LF_ERROR_IO)


def test_sequence_from_callback(lib, hv, handles, frames):
    asked = []

    def load(user, index, out, count):
        asked.append(index)
        if index == 12:
            return 5
        ct.memmove(out, frames[index].ctypes.data, count * 4)
        return 0
    fn = lf.LOAD_FRAME_FN(load)
    s = handles.seq()
    g = grid_struct()
    check(lib, lib.lf_sequence_from_callback(hv, ct.byref(g), 24.0, 14, fn, None, ct.byref(s)))
    out = np.empty(frames[0].size, np.float32)
    check(lib, lib.lf_sequence_read_frame(s, 4, lf.float_ptr(out), out.size))
    assert np.array_equal(out, frames[4].ravel())
    check(lib, lib.lf_sequence_read_frame(s, 12, lf.float_ptr(out), out.size), lf.LF_ERROR_CALLBACK)
    assert "returned 5 for frame 12" in last_error(lib)
    # A bake that needs frames 0..10 never asks for 12; a simple loop of 13 frames does, and fails cleanly.
    asked.clear()
    f = handles.field()
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib)), ct.byref(encode_options(lib)), ct.byref(f)))
    assert max(asked) == 10
    o = bake_options(lib, schedule=lf.LF_SCHEDULE_SIMPLE, loop=13)
    check(lib, lib.lf_bake(s, ct.byref(o), None, ct.byref(lf.Fld())), lf.LF_ERROR_CALLBACK)
    bad = grid_struct()
    check(lib, lib.lf_sequence_from_callback(hv, ct.byref(bad), 24.0, 0, fn, None, ct.byref(lf.Seq())),
          lf.LF_ERROR_INVALID_ARGUMENT)


# ---------------------------------------------------------------- bake


def test_bake_plan(lib, hv, handles, frames):
    s = sequence(lib, hv, handles, frames)
    p = lf.BakePlanInfo()
    p.size = ct.sizeof(p)
    check(lib, lib.lf_bake_plan(s, ct.byref(bake_options(lib)), ct.byref(p)))
    assert (p.loop, p.required_frames, p.block_count) == (8, 11, 4)
    assert p.cover_groups >= 4
    check(lib, lib.lf_bake_plan(s, ct.byref(bake_options(lib, schedule=lf.LF_SCHEDULE_SIMPLE)), ct.byref(p)))
    assert (p.required_frames, p.block_count, p.uncovered_voxels, p.cover_groups) == (8, 0, 0, 1)
    # The flow line and block size picked from the frames: as the CLI's --flowline auto picks them.
    check(lib, lib.lf_bake_plan(s, ct.byref(bake_options(lib, flowline_count=0, flowline_auto=1, block_size=0)),
                                ct.byref(p)))
    assert (p.loop, p.block_count, p.start, p.step) == (8, 4, 0, 1.0)
    check(lib, lib.lf_bake_plan(s, ct.byref(bake_options(lib, flowline_auto=1, schedule=lf.LF_SCHEDULE_SIMPLE)),
                                ct.byref(p)), lf.LF_ERROR_INVALID_ARGUMENT)
    assert "apply to the staggered schedule, not simple" in last_error(lib)


@pytest.mark.parametrize("change, message", [
    (dict(schedule=3), "lf_bake_options.schedule is 3"),
    (dict(fill=-1), "lf_bake_options.fill is -1"),
    (dict(loop=1), "loop"),
    (dict(blocks=0), "blocks"),
    (dict(block_size=0), "block"),
    (dict(step=-2.0), "step"),  # -1 is LF_STEP_FIT
    (dict(threads=-2), "thread"),
    (dict(flowline_count=-1), "flowline_count"),
    (dict(flowline_count=1), "flow"),
])
def test_bake_refuses_bad_options(lib, hv, handles, frames, change, message):
    s = sequence(lib, hv, handles, frames)
    f = lf.Fld(1)
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib, **change)), None, ct.byref(f)), lf.LF_ERROR_INVALID_ARGUMENT)
    assert message in last_error(lib) and not f.value


def test_bake_refuses_null_flowline_and_bad_encoding(lib, hv, handles, frames):
    s = sequence(lib, hv, handles, frames)
    o = bake_options(lib)
    o.flowline = None
    check(lib, lib.lf_bake(s, ct.byref(o), None, ct.byref(lf.Fld())), lf.LF_ERROR_NULL_POINTER)
    for change in (dict(codec=7), dict(codec=-1), dict(codec=6, tolerance=0.0), dict(codec=6, tolerance=1.5),
                   dict(brick=2), dict(brick=65), dict(frames_per_group=0), dict(zstd_level=40)):
        e = encode_options(lib)
        for k, v in change.items():
            setattr(e, k, v)
        check(lib, lib.lf_bake(s, ct.byref(bake_options(lib)), ct.byref(e), ct.byref(lf.Fld())),
              lf.LF_ERROR_INVALID_ARGUMENT)


def test_bake_refuses_bad_input(lib, hv, handles, frames):
    few = sequence(lib, hv, handles, frames[:10])
    check(lib, lib.lf_bake(few, ct.byref(bake_options(lib)), None, ct.byref(lf.Fld())), lf.LF_ERROR_INVALID_INPUT)
    assert "needs 11 input frames" in last_error(lib) and "has 10" in last_error(lib)
    nan = frames.copy()
    nan[7, 0, 0, 0, 2] = np.inf
    borrowed = sequence(lib, hv, handles, nan, lf.LF_BUFFER_BORROW)  # borrowed: checked when read
    check(lib, lib.lf_bake(borrowed, ct.byref(bake_options(lib)), None, ct.byref(lf.Fld())), lf.LF_ERROR_INVALID_INPUT)
    assert "frame 7" in last_error(lib)


def test_progress_and_cancel(lib, hv, handles, frames):
    s = sequence(lib, hv, handles, frames)
    calls = []

    def progress(user, done, total):
        calls.append((done, total))
        return 1 if done == 3 else 0
    fn = lf.PROGRESS_FN(progress)
    o = bake_options(lib, progress=fn)
    f = lf.Fld(1)
    check(lib, lib.lf_bake(s, ct.byref(o), None, ct.byref(f)), lf.LF_ERROR_CANCELLED)
    assert calls == [(1, 8), (2, 8), (3, 8)] and not f.value
    looped = lf.Seq(1)
    calls.clear()
    check(lib, lib.lf_bake_to_sequence(s, ct.byref(o), ct.byref(looped)), lf.LF_ERROR_CANCELLED)
    assert not looped.value
    o = bake_options(lib, progress=lf.PROGRESS_FN(lambda u, d, t: calls.append(d) or 0))
    calls.clear()
    f = handles.field()
    check(lib, lib.lf_bake(s, ct.byref(o), None, ct.byref(f)))
    assert calls == list(range(1, 9))


def test_bake_equals_dense_bake_and_encode(lib, hv, handles, frames):
    s, f = baked(lib, hv, handles, frames, threads=1)
    looped = handles.seq()
    check(lib, lib.lf_bake_to_sequence(s, ct.byref(bake_options(lib, threads=2)), ct.byref(looped)))
    n = ct.c_int32()
    check(lib, lib.lf_sequence_get_frame_count(looped, ct.byref(n)))
    assert n.value == 8
    a, b = np.empty(frames[0].size, np.float32), np.empty(frames[0].size, np.float32)
    for k in range(8):
        check(lib, lib.lf_field_decode_frame(f, k, lf.float_ptr(a), a.size))
        check(lib, lib.lf_sequence_read_frame(looped, k, lf.float_ptr(b), b.size))
        assert np.array_equal(a, b)
    encoded = handles.field()
    check(lib, lib.lf_encode(looped, ct.byref(encode_options(lib)), ct.byref(encoded)))
    check(lib, lib.lf_field_decode_frame(encoded, 6, lf.float_ptr(a), a.size))
    check(lib, lib.lf_field_decode_frame(f, 6, lf.float_ptr(b), b.size))
    assert np.array_equal(a, b)
    # The same input and options give the same asset, byte for byte (threads do not matter).
    _, again = baked(lib, hv, handles, frames, threads=2)
    assert asset_bytes(lib, f) == asset_bytes(lib, again)


def test_a_directory_is_an_io_error_not_a_bad_asset(lib, hv, tmp_path):
    check(lib, lib.lf_field_open(hv, str(tmp_path).encode(), None, ct.byref(lf.Fld())), lf.LF_ERROR_IO)
    assert "is a directory" in last_error(lib)


def test_field_info_and_provenance(lib, hv, handles, frames):
    _, f = baked(lib, hv, handles, frames, codec="pred")
    i = info(lib, f)
    assert (i.frame_count, i.fps, tuple(i.grid.dims)) == (8, 24.0, GRID["dims"])
    assert tuple(i.bounds_min) == GRID["origin"]
    assert np.allclose(i.bounds_max, np.array(GRID["origin"]) + np.array(GRID["dims"]) * 0.1)
    assert lf.CODECS[i.codec] == "pred" and i.tolerance == 0.005
    assert 0 <= i.max_rel_error <= 0.005 and i.max_speed > 1.0
    assert i.dense_bytes == 8 * 12 * 10 * 16 * 12 and 0 < i.asset_bytes
    assert i.border == lf.LF_BORDER_CLAMP
    js = ct.c_char_p()
    check(lib, lib.lf_field_get_provenance(f, ct.byref(js)))
    p = json.loads(js.value)
    assert p["schedule"]["kind"] == "staggered" and p["schedule"]["loop"] == 8
    assert p["block_count"] == 4 and len(p["blocks"]) == 4 and p["block_size"] == 6 and p["fill"] == "nearest"
    assert p["input"]["frames"] == 14 and p["input"]["name"] == "" and p["flowline"] == FLOWLINE.tolist()


def test_provenance_names_the_input_file(lib, hv, handles, frames, tmp_path):
    path = str(tmp_path / "plume.npy").encode()
    check(lib, lib.lf_sequence_save(sequence(lib, hv, handles, frames), path))
    s = handles.seq()
    check(lib, lib.lf_sequence_open(hv, path, None, ct.byref(s)))
    f = handles.field()
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib)), ct.byref(encode_options(lib)), ct.byref(f)))
    js = ct.c_char_p()
    check(lib, lib.lf_field_get_provenance(f, ct.byref(js)))
    assert json.loads(js.value)["input"]["name"] == path.decode()


# ---------------------------------------------------------------- assets


def test_save_open_and_memory(lib, hv, handles, frames, tmp_path):
    _, f = baked(lib, hv, handles, frames, codec="pred")
    path = str(tmp_path / "loop.lfld").encode()
    check(lib, lib.lf_field_save(f, path))
    data = asset_bytes(lib, f)
    assert open(path, "rb").read() == data
    opened = handles.field()
    check(lib, lib.lf_field_open(hv, path, None, ct.byref(opened)))
    assert asset_bytes(lib, opened) == data
    copy = handles.field()
    check(lib, lib.lf_field_open_memory(hv, data, len(data), lf.LF_BUFFER_COPY, None, ct.byref(copy)))
    aligned = np.frombuffer(data, np.uint8).copy()  # numpy allocations are 16-byte aligned
    borrowed = handles.field()
    check(lib, lib.lf_field_open_memory(hv, aligned.ctypes.data, len(data), lf.LF_BUFFER_BORROW, None,
                                        ct.byref(borrowed)))
    pts = random_points(500)
    ref = sample_batch(lib, f, 3.25, pts)
    for g in (opened, copy, borrowed):
        assert np.array_equal(sample_batch(lib, g, 3.25, pts), ref)
    check(lib, lib.lf_field_save(f, str(tmp_path / "none" / "x.lfld").encode()), lf.LF_ERROR_IO)


def test_truncated_and_corrupt_assets_are_refused(lib, hv, handles, frames, tmp_path):
    _, f = baked(lib, hv, handles, frames, codec="pred")
    data = asset_bytes(lib, f)
    g = lf.Fld(1)
    for cut in (0, 1, 8, 64, len(data) // 2, len(data) - 1):
        check(lib, lib.lf_field_open_memory(hv, data[:cut] or b"\0", cut, lf.LF_BUFFER_COPY, None, ct.byref(g)),
              lf.LF_ERROR_INVALID_ASSET)
        assert not g.value
    path = tmp_path / "truncated.lfld"
    path.write_bytes(data[: len(data) - 100])
    check(lib, lib.lf_field_open(hv, str(path).encode(), None, ct.byref(g)), lf.LF_ERROR_INVALID_ASSET)
    assert "truncated.lfld" in last_error(lib)
    flipped = bytearray(data)
    flipped[40] ^= 0xFF
    check(lib, lib.lf_field_open_memory(hv, bytes(flipped), len(data), 0, None, ct.byref(g)), lf.LF_ERROR_INVALID_ASSET)
    check(lib, lib.lf_field_open_memory(hv, b"not an asset" * 100, 1200, 0, None, ct.byref(g)),
          lf.LF_ERROR_INVALID_ASSET)
    aligned = np.frombuffer(data, np.uint8).copy()
    check(lib, lib.lf_field_open_memory(hv, aligned.ctypes.data + 1, len(data) - 1, lf.LF_BUFFER_BORROW, None,
                                        ct.byref(g)), lf.LF_ERROR_INVALID_ARGUMENT)
    check(lib, lib.lf_field_open_memory(hv, data, len(data), 9, None, ct.byref(g)), lf.LF_ERROR_INVALID_ARGUMENT)
    fo = lf.FieldOptions()
    check(lib, lib.lf_field_options_default(ct.byref(fo)))
    fo.border = 2
    check(lib, lib.lf_field_open_memory(hv, data, len(data), 0, ct.byref(fo), ct.byref(g)), lf.LF_ERROR_INVALID_ARGUMENT)
    check(lib, lib.lf_field_open(hv, str(tmp_path / "missing.lfld").encode(), None, ct.byref(g)), lf.LF_ERROR_IO)


def test_retain_release(lib, hv, handles, frames):
    s = sequence(lib, hv, handles, frames)
    f = lf.Fld()
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib)), ct.byref(encode_options(lib)), ct.byref(f)))
    check(lib, lib.lf_field_retain(f))
    check(lib, lib.lf_field_release(f))
    assert info(lib, f).frame_count == 8  # still alive: one reference left
    # A sequence over the field keeps it alive after the field's last release.
    decoded = handles.seq()
    check(lib, lib.lf_sequence_from_field(f, ct.byref(decoded)))
    check(lib, lib.lf_field_release(f))
    out = np.empty(frames[0].size, np.float32)
    check(lib, lib.lf_sequence_read_frame(decoded, 7, lf.float_ptr(out), out.size))
    assert np.isfinite(out).all()


# ---------------------------------------------------------------- sampling and decoding


def test_sampling(lib, hv, handles, frames):
    _, f = baked(lib, hv, handles, frames)
    frame2 = np.empty(frames[0].shape, np.float32)
    check(lib, lib.lf_field_decode_frame(f, 2, lf.float_ptr(frame2), frame2.size))
    x, y, z = 3, 4, 5
    p = (np.array(GRID["origin"]) + (np.array([x, y, z]) + 0.5) * 0.1).astype(np.float32)
    v = np.empty(3, np.float32)
    check(lib, lib.lf_sample(f, 2.0, lf.float_ptr(p), lf.float_ptr(v)))
    assert np.allclose(v, frame2[z, y, x], atol=1e-5)
    pts = random_points(1000)
    ref = sample_batch(lib, f, 2.5, pts)
    for t in (2.5 + 8, 2.5 - 8, 2.5 + 800):  # periodic in K
        assert np.array_equal(sample_batch(lib, f, t, pts), ref)
    one = np.empty(3, np.float32)
    for i in (0, 17, 999):
        check(lib, lib.lf_sample(f, 2.5, lf.float_ptr(pts[i]), lf.float_ptr(one)))
        assert np.array_equal(one, ref[i])
    check(lib, lib.lf_sample_batch(f, 0.0, None, 0, None))
    check(lib, lib.lf_sample_batch(f, 0.0, None, 5, lf.float_ptr(v)), lf.LF_ERROR_NULL_POINTER)
    check(lib, lib.lf_sample_batch(f, 0.0, lf.float_ptr(pts), 5, None), lf.LF_ERROR_NULL_POINTER)
    for t in (float("nan"), float("inf"), -float("inf")):
        check(lib, lib.lf_sample(f, t, lf.float_ptr(p), lf.float_ptr(v)), lf.LF_ERROR_INVALID_ARGUMENT)
        check(lib, lib.lf_sample_batch(f, t, lf.float_ptr(pts), 5, lf.float_ptr(ref)), lf.LF_ERROR_INVALID_ARGUMENT)
    # One non-finite point is the caller's argument, named by its coordinate's index.
    for i, bad in ((0, float("nan")), (1, float("inf")), (2, -float("inf"))):
        q = pts[0].copy()
        q[i] = bad
        check(lib, lib.lf_sample(f, 1.0, lf.float_ptr(q), lf.float_ptr(one)), lf.LF_ERROR_INVALID_ARGUMENT)
        name = "nan" if i == 0 else "inf" if i == 1 else "-inf"
        assert last_error(lib) == f"lf_sample: xyz[{i}] is {name}, not a finite coordinate"
    # A non-finite point gives NaN, not a failure of the whole batch.
    odd = pts[:3].copy()
    odd[1, 0] = np.nan
    out = sample_batch(lib, f, 1.0, odd)
    assert np.isnan(out[1]).all() and np.isfinite(out[[0, 2]]).all()


def test_border_modes(lib, hv, handles, frames):
    _, f = baked(lib, hv, handles, frames)
    data = asset_bytes(lib, f)
    fo = lf.FieldOptions()
    check(lib, lib.lf_field_options_default(ct.byref(fo)))
    fo.border = lf.LF_BORDER_ZERO
    z = handles.field()
    check(lib, lib.lf_field_open_memory(hv, data, len(data), 0, ct.byref(fo), ct.byref(z)))
    assert info(lib, z).border == lf.LF_BORDER_ZERO
    far = np.array([[50.0, 50.0, 50.0]], np.float32)
    assert np.array_equal(sample_batch(lib, z, 1.0, far), np.zeros((1, 3), np.float32))
    assert sample_batch(lib, f, 1.0, far)[0, 2] > 0.5
    inside = random_points(200, margin=-0.1)
    assert np.array_equal(sample_batch(lib, z, 1.0, inside), sample_batch(lib, f, 1.0, inside))


def test_decode_frames(lib, hv, handles, frames):
    _, f = baked(lib, hv, handles, frames, codec="half")
    a = np.empty(frames[0].size, np.float32)
    h = np.empty(frames[0].size, np.uint16)
    check(lib, lib.lf_field_decode_frame(f, 3, lf.float_ptr(a), a.size))
    check(lib, lib.lf_field_decode_frame_half(f, 3, h.ctypes.data_as(ct.POINTER(ct.c_uint16)), h.size))
    assert np.array_equal(h.view(np.float16).astype(np.float32), a)  # a half field decodes to exact halves
    for k in (-1, 8, 1000):
        check(lib, lib.lf_field_decode_frame(f, k, lf.float_ptr(a), a.size), lf.LF_ERROR_OUT_OF_RANGE)
    check(lib, lib.lf_field_decode_frame(f, 0, lf.float_ptr(a), a.size - 1), lf.LF_ERROR_BUFFER_TOO_SMALL)
    check(lib, lib.lf_field_decode_frame_half(f, 0, h.ctypes.data_as(ct.POINTER(ct.c_uint16)), 3),
          lf.LF_ERROR_BUFFER_TOO_SMALL)
    check(lib, lib.lf_field_decode_frame(f, 0, None, a.size), lf.LF_ERROR_NULL_POINTER)


def test_decode_threads_give_the_same_frame(lib, hv, handles, frames):
    _, f = baked(lib, hv, handles, frames, codec="pred")
    data = asset_bytes(lib, f)
    one = np.empty(frames[0].size, np.float32)
    check(lib, lib.lf_field_decode_frame(f, 5, lf.float_ptr(one), one.size))
    for threads in (0, 2, 7):
        fo = lf.FieldOptions(size=ct.sizeof(lf.FieldOptions))
        check(lib, lib.lf_field_options_default(ct.byref(fo)))
        assert fo.decode_threads == 1
        fo.decode_threads = threads
        g = handles.field()
        check(lib, lib.lf_field_open_memory(hv, data, len(data), 0, ct.byref(fo), ct.byref(g)))
        many = np.empty_like(one)
        check(lib, lib.lf_field_decode_frame(g, 5, lf.float_ptr(many), many.size))
        assert np.array_equal(many, one)
    fo.decode_threads = -3
    check(lib, lib.lf_field_open_memory(hv, data, len(data), 0, ct.byref(fo), ct.byref(lf.Fld())),
          lf.LF_ERROR_INVALID_ARGUMENT)
    assert "lf_field_options.decode_threads is -3" in last_error(lib)


@pytest.mark.parametrize("function, struct, older_size", [
    ("lf_field_options_default", lf.FieldOptions, 16),
    ("lf_field_options_default", lf.FieldOptions, 24),
    ("lf_bake_options_default", lf.BakeOptions, 80),
    ("lf_bake_options_default", lf.BakeOptions, 96),
])
def test_defaults_write_only_an_older_callers_size(lib, function, struct, older_size):
    # A caller built against an earlier header sets size first and gets that many bytes, no more.
    buffer = (ct.c_uint8 * (ct.sizeof(struct) + 16))(*([0xAB] * (ct.sizeof(struct) + 16)))
    o = struct.from_buffer(buffer)
    o.size = older_size
    check(lib, getattr(lib, function)(ct.byref(o)))
    assert o.size == older_size
    assert bytes(buffer[older_size:]) == b"\xab" * (len(buffer) - older_size)
    # Any other size (zero, never set): the whole struct.
    o.size = 0
    check(lib, getattr(lib, function)(ct.byref(o)))
    assert o.size == ct.sizeof(struct) and bytes(buffer[ct.sizeof(struct):]) == b"\xab" * 16


def test_concurrent_sampling_equals_single_threaded(lib, hv, handles):
    big = make_frames(count=14, dims=(24, 20, 32))
    s = sequence(lib, hv, handles, big)
    f = handles.field()
    g = grid_struct(dims=(24, 20, 32))
    check(lib, lib.lf_bake(s, ct.byref(bake_options(lib, flowline=[[0.6, 0.5, 0.1], [0.6, 0.5, 3.1]])),
                           ct.byref(encode_options(lib, "pred", brick=8)), ct.byref(f)))
    rng = np.random.default_rng(7)
    lo, hi = np.array(GRID["origin"]), np.array(GRID["origin"]) + np.array([24, 20, 32]) * 0.1
    pts = (lo + (hi - lo) * rng.random((20000, 3))).astype(np.float32)
    times = [0.0, 1.5, 3.75, 7.9, 12.2, -4.4]
    reference = {t: sample_batch(lib, f, t, pts) for t in times}
    del g
    results, errors = {}, []

    def worker(w):
        try:
            for rep in range(3):
                for t in times[w % len(times):] + times[: w % len(times)]:
                    out = sample_batch(lib, f, t, pts)
                    if not np.array_equal(out, reference[t]):
                        errors.append((w, t))
            # single points from many threads too
            one = np.empty(3, np.float32)
            for i in range(0, 20000, 997):
                check(lib, lib.lf_sample(f, 3.75, lf.float_ptr(pts[i]), lf.float_ptr(one)))
                if not np.array_equal(one, reference[3.75][i]):
                    errors.append((w, "single", i))
            results[w] = True
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append((w, repr(e)))
    threads = [threading.Thread(target=worker, args=(w,)) for w in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == [] and len(results) == 8


def test_metrics(lib, hv, handles, frames):
    s, f = baked(lib, hv, handles, frames, threads=1)
    decoded, looped = handles.seq(), handles.seq()
    check(lib, lib.lf_sequence_from_field(f, ct.byref(decoded)))
    check(lib, lib.lf_bake_to_sequence(s, ct.byref(bake_options(lib)), ct.byref(looped)))
    m, d = lf.Metrics(), lf.Metrics()
    m.size = d.size = ct.sizeof(m)
    check(lib, lib.lf_measure_loop(decoded, s, 0, 11, 1, ct.byref(m)))
    check(lib, lib.lf_measure_loop(looped, s, 0, 11, 1, ct.byref(d)))
    assert bytes(m) == bytes(d)  # raw codec: the same frames, the same figures
    assert m.seam_ratio > 0 and 0 <= m.worst_step < 8 and 0.5 < m.energy_retention < 1.5
    assert m.seam_excess > 0 and m.step_prominence > 0 and m.detail > 0 and m.high_k > 0
    assert m.input_step_rms_max >= m.input_step_rms_median > 0
    # The input against itself, not periodic: its own row (seam ratio 1 by definition of the ratio's median).
    check(lib, lib.lf_measure_loop(s, s, 0, 0, 0, ct.byref(d)))
    assert d.energy_retention == pytest.approx(1.0) and d.divergence_ratio == pytest.approx(1.0)
    # The second list measures the input exactly as the loop: every ratio is 1.
    assert (d.seam_excess, d.step_prominence, d.detail, d.high_k) == (1.0, 1.0, 1.0, 1.0)
    # A simple loop jumps more at its seam than the staggered loop.
    simple = handles.seq()
    check(lib, lib.lf_bake_to_sequence(s, ct.byref(bake_options(lib, schedule=lf.LF_SCHEDULE_SIMPLE)),
                                       ct.byref(simple)))
    sm = lf.Metrics()
    sm.size = ct.sizeof(sm)
    check(lib, lib.lf_measure_loop(simple, s, 0, 8, 1, ct.byref(sm)))
    assert sm.seam_ratio > m.seam_ratio
    # A caller of the struct as first shipped (up to input_step_rms_median) gets those fields, nothing past them.
    first = lf.Metrics._fields_[:lf.Metrics._fields_.index(("seam_excess", ct.c_double))]
    Old = type("OldMetrics", (ct.Structure,), {"_fields_": first})
    assert ct.sizeof(Old) == lf.Metrics.seam_excess.offset
    buffer = (ct.c_ubyte * ct.sizeof(lf.Metrics))(*([0xAB] * ct.sizeof(lf.Metrics)))
    old = Old.from_buffer(buffer)
    old.size = ct.sizeof(Old)
    check(lib, lib.lf_measure_loop(decoded, s, 0, 11, 1, ct.cast(buffer, ct.POINTER(lf.Metrics))))
    assert [getattr(old, f[0]) for f in first[1:]] == [getattr(m, f[0]) for f in first[1:]]
    assert bytes(buffer[ct.sizeof(Old):]) == b"\xab" * (ct.sizeof(lf.Metrics) - ct.sizeof(Old))
    old.size += 8
    check(lib, lib.lf_measure_loop(decoded, s, 0, 11, 1, ct.cast(buffer, ct.POINTER(lf.Metrics))),
          lf.LF_ERROR_STRUCT_SIZE)
    check(lib, lib.lf_measure_loop(decoded, s, 0, 15, 1, ct.byref(m)), lf.LF_ERROR_INVALID_ARGUMENT)
    check(lib, lib.lf_measure_loop(decoded, s, -1, 3, 1, ct.byref(m)), lf.LF_ERROR_INVALID_ARGUMENT)
    other = sequence(lib, hv, handles, make_frames(count=14, dims=(6, 5, 8)))
    check(lib, lib.lf_measure_loop(decoded, other, 0, 0, 1, ct.byref(m)), lf.LF_ERROR_INVALID_ARGUMENT)
    assert "grid" in last_error(lib)
