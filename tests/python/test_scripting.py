"""The module as a script uses it (issue 16): the README's Python section run as written, short
TypeErrors that name the argument, the dtype rule, K >= 2, path-like objects, the plan and its
coverage warnings, and the progress callback's contract."""
import json
import logging
import os
import re
import threading
import warnings

import numpy as np
import pytest

from lf_testdata import BAKE, FLOWLINE, GRID, REPO, make_frames, random_points

loopfield = pytest.importorskip("loopfield")

PLACE = dict(origin=GRID["origin"], voxel_size=GRID["voxel_size"])
# Blocks that cover the whole 12 x 10 x 16 grid: a bake that must not warn.
COVERING = dict(BAKE, block_size=12)


@pytest.fixture(scope="module")
def frames():
    return make_frames()


@pytest.fixture(scope="module")
def field(frames):
    return loopfield.bake(frames, flowline=FLOWLINE, **COVERING, **PLACE, codec="raw")


@pytest.fixture
def no_coverage_warnings():
    with warnings.catch_warnings():
        warnings.simplefilter("error", loopfield.CoverageWarning)
        yield


# ---- the README ----

def readme_python_section():
    text = open(os.path.join(REPO, "README.md"), encoding="utf-8").read()
    start = text.index("\n## From Python\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end >= 0 else len(text)]


def plume_frames(count=120, dims=(16, 16, 32)):
    """A small rising plume: upward flow concentrated round an off-centre axis, with a wave that
    climbs it and a gentle swirl, on an otherwise still grid."""
    nx, ny, nz = dims
    t = np.arange(count, dtype=np.float64)[:, None, None, None]
    z = np.arange(nz)[None, :, None, None]
    y = np.arange(ny)[None, None, :, None]
    x = np.arange(nx)[None, None, None, :]
    cx, cy = 0.45 * nx + 0.6 * np.sin(0.05 * t), 0.55 * ny
    r2 = (x - cx) ** 2 + (y - cy) ** 2
    core = np.exp(-r2 / (2 * 2.0 ** 2))
    wave = 1.0 + 0.4 * np.sin(0.35 * z - 0.23 * t) + 0.1 * np.sin(0.9 * x + 0.17 * t)
    f = np.zeros((count, nz, ny, nx, 3), np.float32)
    f[..., 0] = -0.3 * (y - cy) * core * wave
    f[..., 1] = 0.3 * (x - cx) * core * wave
    f[..., 2] = 2.0 * core * wave
    return f


def test_readme_python_examples_run(tmp_path, monkeypatch, capsys):
    """Every ```python block of the README's "From Python" section, in order, in one namespace, as
    a user would paste them, in a directory holding the frames.npy the example loads."""
    blocks = re.findall(r"```python\n(.*?)```", readme_python_section(), re.S)
    assert len(blocks) >= 3
    frames = plume_frames()
    np.save(tmp_path / "frames.npy", frames)
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__readme__"}
    with warnings.catch_warnings():  # the example sets a warnings filter of its own
        warnings.simplefilter("default")
        for i, block in enumerate(blocks):
            exec(compile(block, "README.md (python block %d)" % (i + 1), "exec"), namespace)
    out = capsys.readouterr().out
    # What the example claims, checked.
    assert os.path.exists(tmp_path / "plume.lfld")
    field, plan = namespace["field"], namespace["plan"]
    assert field.frame_count == 60 == plan["plan"]["loop"] and field.codec == "pred"
    assert namespace["v"].shape == (10000, 3) and namespace["v"].dtype == np.float32
    assert namespace["first"].shape == frames.shape[1:] and namespace["every"].shape == (60,) + frames.shape[1:]
    assert namespace["dense"].shape == (60,) + frames.shape[1:] and namespace["small"].codec == "zfp4d"
    assert namespace["copy"].border == "zero"
    fire = namespace["fire"]
    assert fire["frames"].shape[0] == 3 * 60 and fire["frames"].dtype == np.uint8
    assert fire["input_frames"].shape[0] == len(frames) - 60 and fire["metrics"]["flame_jerk_prominence"] > 0
    assert plan["coverage"]["energy_covered"] >= 0.5 and plan["warnings"] == []
    assert "baked 60 of 60" in out and "cancelled after 10 frames" in out
    assert "a loop of K = 60 with a seam blend of 40 needs at least" in out  # the short input's error, printed


def test_readme_python_section_names_every_public_function():
    section = readme_python_section()
    for name in loopfield.__all__:
        if name != "__version__":
            assert name in section, name
    for member in dir(loopfield.Field):
        if not member.startswith("_"):
            assert member in section, "Field." + member
    # The rules the section states.
    for claim in ("converted to float32 with a copy", "K ≥ 2", "os.PathLike", "progress(done, total)",
                  "a true value cancels", "CoverageWarning", "TypeError"):
        assert claim in section, claim


def test_docstrings_state_the_rules():
    for f in (loopfield.bake, loopfield.bake_frames, loopfield.plan):
        assert "converted to float32 with a copy" in f.__doc__ and "or a path" in f.__doc__
    for f in (loopfield.bake, loopfield.bake_frames):
        doc = f.__doc__
        assert "progress(done, total)" in doc and "a true value (True) cancels" in doc
        assert "loopfield.Cancelled" in doc and "raised again" in doc and "CoverageWarning" in doc
    for f in (loopfield.encode, loopfield.metrics, loopfield.Field.sample):
        assert "converted to float32 with a copy" in f.__doc__
    assert "K >= 2" in loopfield.encode.__doc__
    # The first docstring line is the signature, the arguments by name.
    assert loopfield.bake.__doc__.startswith("bake(frames: ")
    assert loopfield.Field.sample.__doc__.startswith("sample(t: float, points: ")


# ---- TypeErrors: short, naming the argument, never the array ----

def big_frames():
    return np.random.default_rng(0).random((12, 8, 8, 8, 3)).astype(np.float32)


TYPE_ERRORS = [
    (lambda f: loopfield.bake(f, 60), "takes 1 positional argument (frames) but 2 were given"),
    (lambda f: loopfield.bake(), "missing required argument 'frames'"),
    (lambda f: loopfield.bake(f, frames=f), "multiple values for argument 'frames'"),
    (lambda f: loopfield.bake(f, blocks=2.5), "blocks: expected an int, got float 2.5"),
    (lambda f: loopfield.bake(f, blocks="4"), "blocks: expected an int, got str '4'"),
    (lambda f: loopfield.bake(f, loop=60.0), "loop: expected an int K or a range (MIN, MAX), got float 60.0"),
    (lambda f: loopfield.bake(f, loop=(10, "x")), "loop[1]: expected an int"),
    (lambda f: loopfield.bake(f, start=1.5), "start: expected an int frame or 'auto'"),
    (lambda f: loopfield.bake(f, schedule=3), "schedule: expected a str, got int 3"),
    (lambda f: loopfield.bake(f, keep_variance="yes"), "keep_variance: expected True or False, got str 'yes'"),
    (lambda f: loopfield.bake(f, voxel_size="0.1"), "voxel_size: expected a number, got str '0.1'"),
    (lambda f: loopfield.bake(f, origin=0.0), "origin: expected 3 numbers (x, y, z), got float 0.0"),
    (lambda f: loopfield.bake(f, origin=(0, "a", 0)), "origin[1]: expected a number, got str 'a'"),
    (lambda f: loopfield.bake(f, progress=3), "progress: expected a callable"),
    (lambda f: loopfield.bake(f, flowline=f), "flowline: expected"),  # shape, not dtype: ValueError below
    (lambda f: loopfield.bake(f.astype(np.int64)), "frames: expected a float32 array of shape "
                                                   "(F, nz, ny, nx, 3), got dtype int64 shape (12, 8, 8, 8, 3)"),
    (lambda f: loopfield.bake({"a": 1}), "frames: expected a float32 array of shape (F, nz, ny, nx, 3), got dict"),
    (lambda f: loopfield.bake_frames(f, loop=[8]), None),  # a ValueError (a range of 1 value)
    (lambda f: loopfield.encode(f, brick=None), "brick: expected an int, got None"),
    (lambda f: loopfield.encode(f, 8), "takes 1 positional argument (frames) but 2 were given"),
    (lambda f: loopfield.metrics(f, f, count="all"), "count: expected an int, got str 'all'"),
    (lambda f: loopfield.metrics(f), "missing required argument 'input'"),
    (lambda f: loopfield.metrics(f, f.astype(np.complex64)), "input: expected a float32 array of shape "
                                                             "(F, nz, ny, nx, 3), got dtype complex64"),
    (lambda f: loopfield.load_frames(3), "path: expected a path (str or os.PathLike), got int 3"),
    (lambda f: loopfield.load_frames("x.npy", fill_gaps=1), "fill_gaps: expected True or False, got int 1"),
    (lambda f: loopfield.open(3.5), "source: expected a path (str or os.PathLike) or the asset's bytes, got float"),
    (lambda f: loopfield.open("x.lfld", border=None), "border: expected a str, got None"),
    (lambda f: loopfield.plan(f, fps=[24]), "fps: expected a number, got list of 1 items"),
]


@pytest.mark.parametrize("call, message", TYPE_ERRORS)
def test_type_errors_name_the_argument_and_are_short(call, message):
    f = big_frames()
    with pytest.raises((TypeError, ValueError)) as e:
        call(f)
    text = str(e.value)
    if message is not None:
        assert isinstance(e.value, TypeError) or message == "flowline: expected", text
        assert message in text
    assert len(text) < 300, text
    assert "array(" not in text and "incompatible function arguments" not in text and "[[" not in text


@pytest.mark.parametrize("method, message", [
    (lambda fl, p: fl.sample(p), "sample() missing required argument 'points'"),
    (lambda fl, p: fl.sample("now", p), "t: expected a number, got str 'now'"),
    (lambda fl, p: fl.sample(1.0, p, 2), "takes 2 positional arguments (t, points) but 3 were given"),
    (lambda fl, p: fl.sample(1.0, p.astype(np.int32)), "points: expected a float32 array of shape (..., 3), "
                                                       "got dtype int32 shape (5000, 3)"),
    (lambda fl, p: fl.sample(1.0, p > 0), "points: expected a float32 array of shape (..., 3), got dtype bool"),
    (lambda fl, p: fl.sample(1.0, pts=p), "unexpected keyword argument 'pts'"),
    (lambda fl, p: fl.frame(1.5), "k: expected an int, got float 1.5"),
    (lambda fl, p: fl.frame(0, dtype="no such type"), "dtype: expected numpy.float32 or numpy.float16"),
    (lambda fl, p: fl.save(3), "path: expected a path (str or os.PathLike), got int 3"),
    (lambda fl, p: fl.save(), "save() missing required argument 'path'"),
])
def test_field_method_type_errors(field, method, message):
    points = random_points(5000)
    with pytest.raises(TypeError) as e:
        method(field, points)
    text = str(e.value)
    assert message in text and len(text) < 300 and "array(" not in text, text


def test_an_unknown_keyword_is_named_with_the_valid_ones(frames):
    with pytest.raises(TypeError) as e:
        loopfield.bake(frames, voxelsize=0.1)
    text = str(e.value)
    assert text.startswith("bake() got an unexpected keyword argument 'voxelsize' (did you mean 'voxel_size'?); "
                           "its arguments: frames, loop, schedule, flowline, blocks, block_size,")
    assert text.endswith(", progress, border, channels, vdb_out")
    # Every keyword listed, no value shown: longer than the other messages only by the list.
    assert len(text) < 450 and "array(" not in text and "0.1" not in text
    with pytest.raises(TypeError, match=r"^encode\(\) got an unexpected keyword argument 'loop'; its arguments: "
                                        r"frames, origin, voxel_size, fps, codec, tolerance, brick, "
                                        r"frames_per_group, threads, zstd_level, border$"):
        loopfield.encode(frames, loop=8)
    with pytest.raises(TypeError, match=r"^Field.frame\(\) got an unexpected keyword argument 'kind'; its "
                                        r"arguments: k, dtype$"):
        loopfield.open(loopfield.bake(frames, flowline=FLOWLINE, **COVERING, **PLACE).to_bytes()).frame(kind=0)


def test_an_int_out_of_range_is_named():
    f = big_frames()
    for value in (2**31, 2**63, -(2**40)):
        with pytest.raises(OverflowError) as e:
            loopfield.bake(f, blocks=value)
        assert str(e.value).startswith("blocks: ") and "out of range" in str(e.value) and len(str(e.value)) < 300
    with pytest.raises(OverflowError, match=r"^voxel_size: int 1000.* is out of range for a float"):
        loopfield.bake(f, voxel_size=10**400)


def test_keywords_accept_numpy_scalars(frames, field):
    np_field = loopfield.bake(frames, flowline=FLOWLINE, loop=np.int64(8), blocks=np.int32(4),
                              block_size=np.int16(12), origin=np.array(GRID["origin"]),
                              voxel_size=np.float64(0.1), codec="raw", keep_variance=np.bool_(True))
    assert np_field.to_bytes() == field.to_bytes()
    points = random_points(10)
    assert np.array_equal(field.sample(np.float32(1.5), points), field.sample(1.5, points))
    assert np.array_equal(field.frame(np.int64(3)), field.frame(3))
    assert np.array_equal(field.sample(t=1.5, points=points), field.sample(1.5, points))


# ---- dtypes ----

def test_float32_as_is_float64_and_float16_converted(frames, field):
    args = dict(flowline=FLOWLINE, **COVERING, **PLACE, codec="raw")
    assert loopfield.bake(frames.astype(np.float64), **args).to_bytes() == field.to_bytes()
    half = frames.astype(np.float16)
    assert loopfield.bake(half, **args).to_bytes() == loopfield.bake(half.astype(np.float32), **args).to_bytes()
    assert np.array_equal(loopfield.bake_frames(frames.astype(np.float64), flowline=FLOWLINE, **COVERING, **PLACE),
                          field.frames())
    big_endian = frames.astype(">f4")
    assert loopfield.bake(big_endian, **args).to_bytes() == field.to_bytes()
    # Points too: float64 points round to the float32 the sampler takes.
    pts = random_points(100)
    assert np.array_equal(field.sample(0.5, pts.astype(np.float64)), field.sample(0.5, pts))
    assert np.array_equal(field.sample(0.5, pts.tolist()), field.sample(0.5, pts))
    assert np.array_equal(field.sample(0.5, [[0, 0, 1]]), field.sample(0.5, [[0.0, 0.0, 1.0]]))  # a list of ints


@pytest.mark.parametrize("dtype", [np.int64, np.int16, np.uint8, np.bool_, np.complex128])
def test_int_bool_and_complex_arrays_are_refused_naming_the_dtype(frames, field, dtype):
    name = np.dtype(dtype).name
    cast = frames.astype(dtype)
    expected = r"frames: expected a float32 array of shape \(F, nz, ny, nx, 3\), got dtype " + name
    with pytest.raises(TypeError, match=expected):
        loopfield.bake(cast, flowline=FLOWLINE, **BAKE, **PLACE)
    with pytest.raises(TypeError, match=expected):
        loopfield.bake_frames(cast, flowline=FLOWLINE, **BAKE, **PLACE)
    with pytest.raises(TypeError, match=expected):
        loopfield.plan(cast, flowline=FLOWLINE, **BAKE, **PLACE)
    with pytest.raises(TypeError, match=expected.replace("(F,", "(K,")):
        loopfield.encode(cast[:8])
    with pytest.raises(TypeError, match=r"input: expected a float32 array .* got dtype " + name):
        loopfield.metrics(field, cast)
    with pytest.raises(TypeError, match=r"loop: expected a float32 array of shape \(K, .* got dtype " + name):
        loopfield.metrics(cast[:8], frames, **PLACE)
    with pytest.raises(TypeError, match=r"points: expected a float32 array of shape \(\.\.\., 3\), got dtype " + name):
        field.sample(0.0, random_points(4).astype(dtype))
    with pytest.raises(TypeError, match=r"flowline: expected a float32 array of shape \(points, 3\), got dtype " + name):
        loopfield.bake(frames, flowline=FLOWLINE.astype(dtype), **BAKE, **PLACE)


def test_lists_of_bools_or_strings_are_refused():
    with pytest.raises(TypeError, match=r"flowline: .* got a list read as dtype bool shape \(2, 3\)"):
        loopfield.bake(make_frames(), flowline=[[True, False, True]] * 2, **BAKE, **PLACE)
    with pytest.raises(TypeError, match=r"points: .* got a list read as dtype <U1"):
        loopfield.open(loopfield.bake(make_frames(), flowline=FLOWLINE, **COVERING, **PLACE).to_bytes()).sample(
            0, [["a", "b", "c"]])
    with pytest.raises(TypeError, match=r"points: .* got list of 2 items that NumPy cannot read as one"):
        loopfield.open(loopfield.bake(make_frames(), flowline=FLOWLINE, **COVERING, **PLACE).to_bytes()).sample(
            0, [[1, 2, 3], [1, 2]])


def test_non_contiguous_arrays(frames, field):
    args = dict(flowline=FLOWLINE, **COVERING, **PLACE, codec="raw")
    # Every other frame of a longer run, a reversed axis, and Fortran order: each baked as its copy.
    twice = np.repeat(frames, 2, axis=0)[::2]
    assert not twice.flags.c_contiguous
    assert loopfield.bake(twice, **args).to_bytes() == field.to_bytes()
    flipped = frames[:, ::-1]
    assert loopfield.bake(flipped, **args).to_bytes() == loopfield.bake(flipped.copy(), **args).to_bytes()
    fortran = np.asfortranarray(frames)
    assert loopfield.bake(fortran, **args).to_bytes() == field.to_bytes()
    assert loopfield.encode(np.asfortranarray(field.frames()), codec="raw", **PLACE).frame_count == 8
    pts = random_points(200)
    strided = np.repeat(pts, 2, axis=0)[::2]
    assert np.array_equal(field.sample(1.0, strided), field.sample(1.0, pts))
    assert np.array_equal(field.sample(1.0, np.asfortranarray(pts)), field.sample(1.0, pts))
    assert loopfield.metrics(field, twice, count=11).as_dict() == loopfield.metrics(field, frames, count=11).as_dict()


# ---- K >= 2 everywhere ----

def test_a_loop_has_at_least_two_frames(frames, field):
    looped = field.frames()
    with pytest.raises(loopfield.Error, match=r"frames: a loop needs K >= 2 frames, got K = 1"):
        loopfield.encode(looped[:1], **PLACE)
    with pytest.raises(loopfield.Error, match=r"frames: a loop needs K >= 2 frames, got K = 0"):
        loopfield.encode(looped[:0], **PLACE)
    with pytest.raises(loopfield.Error, match=r"loop: a loop needs K >= 2 frames, got K = 1"):
        loopfield.metrics(looped[:1], frames, **PLACE)
    with pytest.raises(loopfield.Error, match=r"loop length K is 1, must be at least 2"):
        loopfield.bake(frames, loop=1, flowline=FLOWLINE, **PLACE)
    with pytest.raises(loopfield.Error, match=r"loop length K is 1, must be at least 2"):
        loopfield.plan(frames, loop=1, flowline=FLOWLINE, **PLACE)
    assert loopfield.encode(looped[:2], codec="raw", **PLACE).frame_count == 2


# ---- paths ----

def test_path_like_objects_everywhere(frames, field, tmp_path):
    path = tmp_path / "loop.lfld"
    field.save(path)  # pathlib.Path
    assert loopfield.open(path).to_bytes() == field.to_bytes()
    field.save(str(tmp_path / "str.lfld"))
    field.save(os.fsencode(str(tmp_path / "bytes.lfld")))  # a bytes path, as os functions take
    assert loopfield.open(tmp_path / "bytes.lfld").to_bytes() == field.to_bytes()

    class Custom:  # any os.PathLike
        def __fspath__(self):
            return str(path)
    assert loopfield.open(Custom()).to_bytes() == field.to_bytes()
    npy = tmp_path / "in.npy"
    np.save(npy, frames)
    loaded, grid = loopfield.load_frames(npy, **PLACE)
    assert np.array_equal(loaded, frames)
    # bake, bake_frames and plan read a path through the input layer.
    args = dict(flowline=FLOWLINE, **COVERING, codec="raw")
    from_file = loopfield.bake(npy, **grid, **args)
    assert np.array_equal(from_file.frames(), field.frames())
    assert json.loads(from_file.provenance)["input"]["name"] == str(npy)
    assert np.array_equal(loopfield.bake_frames(npy, flowline=FLOWLINE, **COVERING, **grid),
                          field.frames())
    p = loopfield.plan(npy, **grid, **args)
    assert p["input"]["path"] == str(npy) and p["input"]["frames"] == 14
    assert loopfield.plan(frames, **grid, **args)["input"]["path"] is None
    assert loopfield.bake(path, schedule="simple", loop=8).frame_count == 8  # an asset is an input too
    with pytest.raises(ValueError, match="cannot open"):
        loopfield.bake(tmp_path / "missing.npy", **args)


# ---- the plan and its warnings ----

def test_a_flow_line_in_a_corner_warns(frames):
    # The README's old mistake: world coordinates for a 0.1 voxel grid, the voxel size left out (1),
    # so the line lies in the first voxels.
    with pytest.warns(loopfield.CoverageWarning, match=r"the blocks cover .* of the flow's kinetic energy .* less "
                                                       r"than 50 %; \d+ of 1920 voxels are in no block") as caught:
        loopfield.bake(frames, flowline=[[0.5, 0.5, 0.05], [0.5, 0.5, 1.55]], **BAKE)
    assert "automatic flow line" in str(caught[0].message) and "--flowline" not in str(caught[0].message)
    # A line just outside the grid's corner (by a fifth of a voxel): the blocks pile up at its edge.
    corner = [[-0.62, -0.52, 0.05], [-0.62, -0.52, 1.55]]
    with pytest.warns(loopfield.CoverageWarning) as dense:
        loopfield.bake_frames(frames, flowline=corner, **BAKE, **PLACE)
    assert [w.category for w in dense] == [loopfield.CoverageWarning] * 2
    assert re.match(r"the blocks cover 8.01 % of the flow's kinetic energy", str(dense[0].message))
    assert re.match(r"4 of 4 blocks have their centre outside the grid's voxel centres .* pile up at its edge",
                    str(dense[1].message))
    with pytest.warns(loopfield.CoverageWarning) as planned:
        p = loopfield.plan(frames, flowline=corner, **BAKE, **PLACE)
    assert p["warnings"] == [str(w.message) for w in planned] and len(p["warnings"]) == 2
    assert p["coverage"]["edge_blocks"] == 4 and p["coverage"]["energy_covered"] < 0.5
    assert p["coverage"]["uncovered_voxels"] == 1920 - 4 * 36  # 3 x 3 x 4 voxels of each block inside
    # The warning points at the caller's line, not at the module.
    assert caught[0].filename == __file__


def test_a_covering_plan_does_not_warn(frames, no_coverage_warnings):
    loopfield.bake(frames, flowline=FLOWLINE, **COVERING, **PLACE)
    loopfield.bake(frames, schedule="simple", loop=8, **PLACE)  # no blocks: every voxel loops alike
    assert loopfield.plan(frames, flowline="auto", loop=8, block_size=0, **PLACE)["warnings"] == []


def test_a_warning_as_error_stops_before_baking(frames):
    calls = []
    with warnings.catch_warnings():
        warnings.simplefilter("error", loopfield.CoverageWarning)
        with pytest.raises(loopfield.CoverageWarning):
            loopfield.bake(frames, flowline=[[0.5, 0.5, 0.05], [0.5, 0.5, 1.55]], **BAKE,
                           progress=lambda done, total: calls.append(done))
    assert calls == []


def test_the_plan_equals_the_bake(frames):
    args = dict(flowline=FLOWLINE, **BAKE, **PLACE, codec="raw", step=0.25)  # a fixed step: a fixed input length
    with pytest.warns(loopfield.CoverageWarning):  # these 6-voxel blocks cover a third of the grid
        p = loopfield.plan(frames, **args)
    with pytest.warns(loopfield.CoverageWarning) as baked:
        field = loopfield.bake(frames, **args)
    assert [str(w.message) for w in baked] == p["warnings"]
    prov = json.loads(field.provenance)
    plan, cov, mem = p["plan"], p["coverage"], p["memory"]
    assert plan["loop"] == field.frame_count == prov["schedule"]["loop"]
    assert plan["start"] == prov["schedule"]["start"] and plan["schedule"] == prov["schedule"]["kind"]
    assert plan["frames_needed"] == prov["schedule"]["required_frames"]
    assert plan["block_count"] == prov["block_count"] == len(plan["blocks"]) == 4
    assert plan["block_size"] == prov["block_size"] == 6
    for mine, theirs in zip(plan["blocks"], prov["blocks"]):
        assert list(mine["center"]) == pytest.approx(theirs["center"])
        assert list(mine["begin"]) == theirs["begin"] and list(mine["end"]) == theirs["end"]
        assert mine["phase"] == theirs["phase"]
    assert cov["uncovered_voxels"] == prov["uncovered_voxels"]
    assert cov["voxels"] == 12 * 10 * 16 == cov["covered_voxels"] + cov["uncovered_voxels"]
    # Energy covered: the time-mean |v|^2 inside the blocks over the frames the plan reads (all of them
    # here, fewer than 16), over the whole grid's.
    first, last = plan["frames_read"]["first"], plan["frames_read"]["last"]
    assert cov["frames_sampled"] == last - first + 1
    inside = np.zeros(frames.shape[1:4], bool)
    for b in plan["blocks"]:
        (x0, y0, z0), (x1, y1, z1) = b["begin"], b["end"]
        inside[z0:z1, y0:y1, x0:x1] = True
    energy = (frames[first:last + 1].astype(np.float64) ** 2).sum(axis=(0, 4))
    assert cov["energy_covered"] == pytest.approx(energy[inside].sum() / energy.sum(), rel=1e-9)
    assert cov["covered_voxels"] == inside.sum()
    # The input the plan needs, exactly: one frame fewer is refused by the bake and by the plan.
    needed = plan["frames_needed"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", loopfield.CoverageWarning)
        short = loopfield.bake(frames[:needed], **args)
        assert np.array_equal(short.frames(), field.frames())
        with pytest.raises(loopfield.Error, match=r"needs %d input frames" % needed):
            loopfield.bake(frames[:needed - 1], **args)
        with pytest.raises(loopfield.Error, match=r"^plan: the plan needs %d input frames .*, the input has %d "
                                                  % (needed, needed - 1)):
            loopfield.plan(frames[:needed - 1], **args)
    # Memory: bake()'s, from the plan; the parts add up.
    assert mem["frame_bytes"] == 12 * 10 * 16 * 3 * 4
    assert mem["total_bytes"] == sum(mem[k] for k in ("input_bytes", "output_bytes", "mean_bytes", "plan_bytes",
                                                       "projection_bytes", "encoder_bytes", "channel_bytes"))
    assert mem["channel_bytes"] == 0  # no channels asked for
    assert mem["encoder_bytes"] == 8 * mem["frame_bytes"]  # the default group holds all K = 8 frames
    with pytest.warns(loopfield.CoverageWarning):
        grouped = loopfield.plan(frames, **args, frames_per_group=4)
    assert grouped["memory"]["encoder_bytes"] == 4 * mem["frame_bytes"]
    assert p["input"] == dict(path=None, frames=14, dims=(12, 10, 16), origin=GRID["origin"], voxel_size=0.1,
                              fps=24.0)


def test_the_plan_of_a_short_input_names_both_counts(frames):
    # Fixed step and no seam blend: the plan is made, then the input is found short.
    with pytest.raises(loopfield.Error, match=r"^plan: the plan needs 11 input frames \(start 0 \+ span 11\), "
                                              r"the input has 9"):
        loopfield.plan(frames[:9], flowline=FLOWLINE, **COVERING, **PLACE, overlap="average", fill="nearest",
                       seam_blend=0, step=1.0)


def test_the_plan_of_other_schedules_and_choices(frames):
    p = loopfield.plan(frames, schedule="simple", loop=8, **PLACE)
    assert p["plan"]["blocks"] == [] and p["plan"]["block_size"] == 0 and p["plan"]["step"] is None
    assert p["coverage"]["energy_covered"] == 1.0 and p["coverage"]["uncovered_voxels"] == 0
    auto = loopfield.plan(frames, flowline="auto", loop=8, blocks=4, block_size=0, **PLACE)
    assert any(line.startswith("flowline auto") or "flow" in line for line in auto["choices"])
    assert auto["plan"]["block_size"] > 0
    field = loopfield.bake(frames, flowline="auto", loop=8, blocks=4, block_size=0, **PLACE)
    assert json.loads(field.provenance)["block_size"] == auto["plan"]["block_size"]


def test_bake_logs_its_plan(frames, caplog):
    with caplog.at_level(logging.INFO, logger="loopfield"):
        loopfield.bake(frames, flowline=FLOWLINE, **COVERING, **PLACE)
    lines = [r.getMessage() for r in caplog.records if r.name == "loopfield"]
    assert any(line.startswith("plan    staggered, K = 8") for line in lines)
    assert any(line.startswith("cover   4 blocks cover 100 % of the flow's kinetic energy") for line in lines)


# ---- the progress callback ----

def test_progress_contract(frames):
    seen, threads = [], set()

    def progress(done, total):
        seen.append((done, total))
        threads.add(threading.get_ident())
    args = dict(flowline=FLOWLINE, **COVERING, **PLACE)
    loopfield.bake(frames, **args, progress=progress, threads=2)
    assert seen == [(d, 8) for d in range(1, 9)] and threads == {threading.get_ident()}
    seen.clear()
    loopfield.bake_frames(frames, **args, progress=progress)
    assert seen == [(d, 8) for d in range(1, 9)]
    seen.clear()
    loopfield.plan(frames, **args, progress=progress)  # the frames read to measure the coverage
    assert seen == [(d, 14) for d in range(1, 15)]
    assert loopfield.bake(frames, **args, progress=lambda d, t: None).frame_count == 8  # None goes on
    assert loopfield.bake(frames, **args, progress=lambda d, t: 0).frame_count == 8  # so does a false value
    for cancel in (lambda d, t: True, lambda d, t: d == 3, lambda d, t: "stop"):  # a true value cancels
        with pytest.raises(loopfield.Cancelled):
            loopfield.bake(frames, **args, progress=cancel)
    with pytest.raises(loopfield.Cancelled):
        loopfield.plan(frames, **args, progress=lambda d, t: True)
    with pytest.raises(KeyError):  # an exception stops the bake and is raised again
        loopfield.bake_frames(frames, **args, progress=lambda d, t: {}["missing"])
    assert issubclass(loopfield.Cancelled, loopfield.Error) and issubclass(loopfield.Error, ValueError)
    assert issubclass(loopfield.CoverageWarning, UserWarning)


def test_a_tolerance_with_a_lossless_codec_is_refused(frames):
    for codec in ("raw", "half"):
        with pytest.raises(loopfield.Error, match=r"tolerance: codec '%s' is lossless and takes no tolerance" % codec):
            loopfield.bake(frames, flowline=FLOWLINE, **COVERING, **PLACE, codec=codec, tolerance=0.01)
        looped = loopfield.bake_frames(frames, flowline=FLOWLINE, **COVERING, **PLACE)
        with pytest.raises(loopfield.Error, match="lossless"):
            loopfield.encode(looped, codec=codec, tolerance=0.01)
        assert loopfield.encode(looped, codec=codec).codec == codec
    assert loopfield.encode(looped, codec="pred", tolerance=0.01).tolerance == 0.01


def test_capi_library_path():
    path = loopfield.capi_library_path(bake=True)
    assert path is None or os.path.exists(path)
    with pytest.raises(TypeError, match="bake: expected True or False"):
        loopfield.capi_library_path(bake="yes")


def test_channels_and_velocity_units_are_for_vdb_caches(frames, tmp_path):
    """Scalar channels and the velocity's unit are read from a VDB cache's path: with an array they
    are refused naming the keyword, as is a lone str for channels, and channels need vdb_out."""
    args = dict(loop=8, schedule="simple")
    with pytest.raises(loopfield.Error, match="^channels: scalar grids are read from a VDB cache given by its path"):
        loopfield.bake(frames, channels=["density"], vdb_out=tmp_path / "loop", **args)
    with pytest.raises(TypeError, match=r"^channels: expected a list or tuple of grid names.*got str 'density'"):
        loopfield.bake(frames, channels="density", **args)
    with pytest.raises(TypeError, match=r"^channels\[1\]: expected a str, got int 3"):
        loopfield.plan(frames, channels=["density", 3], **args)
    with pytest.raises(loopfield.Error, match="^velocity_unit: applies to a VDB cache given by its path"):
        loopfield.bake(frames, velocity_unit="mantaflow", **args)
    npy = tmp_path / "frames.npy"
    np.save(npy, frames)
    for call in (loopfield.bake, loopfield.plan):  # plan refuses what bake refuses
        with pytest.raises(loopfield.Error, match="^channels: they are written into the looped VDB sequence; give vdb_out"):
            call(npy, channels=["density"], **args)
    with pytest.raises(TypeError, match="vdb_out"):
        loopfield.plan(npy, vdb_out=3, **args)
    with pytest.raises(loopfield.Error, match="frames.npy: this input carries no scalar grids to loop"):
        loopfield.bake(npy, channels=["density"], vdb_out=tmp_path / "loop", **args)
    assert not (tmp_path / "loop").exists() or not any((tmp_path / "loop").iterdir())


def test_export_frames_writes_one_engine_file_per_frame(field, tmp_path):
    """Unity .vf on the field's grid holds each frame's values exactly; Unreal .fga resampled has
    the size asked for; the paths come back in frame order; an earlier, longer export's frames
    past them are removed, other files kept."""
    (tmp_path / "vf").mkdir()
    stale, kept = tmp_path / "vf" / ("plume.%04d.vf" % (field.frame_count + 3)), tmp_path / "vf" / "plume.notes.vf"
    stale.write_bytes(b"old")
    kept.write_bytes(b"mine")
    paths = field.export_frames("vf", tmp_path / "vf", name="plume")
    assert not stale.exists() and kept.exists()
    assert [os.path.basename(p) for p in paths] == ["plume.%04d.vf" % k for k in range(field.frame_count)]
    for k in (0, field.frame_count - 1):
        frames, _ = loopfield.load_frames(paths[k])
        np.testing.assert_array_equal(frames[0], field.frame(k))
    paths = field.export_frames("fga", tmp_path / "fga", resample=(6, 5, 8))
    frames, _ = loopfield.load_frames(paths[0])
    assert len(paths) == field.frame_count and frames.shape == (1, 8, 5, 6, 3)
    with pytest.raises(loopfield.Error, match="^export_frames: format 'exr' is not one of vf"):
        field.export_frames("exr", tmp_path)
    with pytest.raises(loopfield.Error, match="resample 0, 5, 8 must be at least 1"):
        field.export_frames("fga", tmp_path, resample=(0, 5, 8))
    for bad in (float("nan"), 6.5, 1e20):
        with pytest.raises(loopfield.Error, match="^resample: expected 3 whole numbers of voxels"):
            field.export_frames("fga", tmp_path, resample=(bad, 5, 8))
