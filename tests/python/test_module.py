"""The pybind11 module `loopfield`: NumPy in and out."""
import errno
import json
import os
import re
import sys
import threading
import time

import numpy as np
import pytest

import lf_ctypes
from lf_testdata import BAKE, FLOWLINE, GRID, make_frames, random_points

loopfield = pytest.importorskip("loopfield")

# The shared test data's 4 blocks of 6 voxels cover about 30 % of its flow's energy (a small grid, a
# thin line): bakes of it warn. The warnings themselves are tested in test_scripting.py.
pytestmark = pytest.mark.filterwarnings("ignore::loopfield.CoverageWarning")

PLACE = dict(origin=GRID["origin"], voxel_size=GRID["voxel_size"])


def bake(frames, **kw):
    args = dict(BAKE, flowline=FLOWLINE, codec="raw", brick=8, frames_per_group=4, **PLACE)
    args.update(kw)
    return loopfield.bake(frames, **args)


@pytest.fixture(scope="module")
def field():
    return bake(make_frames())


def test_version():
    assert loopfield.__version__ == "%d.%d.%d" % lf_ctypes.header_version_parts()


def test_bake_returns_a_field(field, frames):
    assert field.frame_count == len(field) == 8
    assert field.fps == 24.0 and field.dims == GRID["dims"] and field.origin == GRID["origin"]
    assert field.voxel_size == 0.1 and field.codec == "raw" and field.border == "clamp"
    lo, hi = field.bounds
    assert lo == GRID["origin"] and np.allclose(hi, np.array(GRID["origin"]) + np.array(GRID["dims"]) * 0.1)
    assert field.max_rel_error == 0.0 and field.byte_size > 0 and field.compression_ratio > 0.5
    p = json.loads(field.provenance)
    assert p["schedule"]["kind"] == "staggered" and p["block_count"] == 4 and len(p["blocks"]) == 4


def test_reprs(field, frames):
    r = repr(field)
    assert r.startswith("<loopfield.Field K=8 ") and "dims=(12, 10, 16)" in r and "codec=raw" in r
    m = loopfield.metrics(field, frames, count=11)
    assert repr(m).startswith("<loopfield.Metrics seam_ratio=")
    assert "seam_ratio" in m.as_dict()


def test_frame_and_frames_match_dense_bake(field, frames):
    dense = loopfield.bake_frames(frames, flowline=FLOWLINE, **BAKE, **PLACE)
    assert dense.shape == (8, 16, 10, 12, 3) and dense.dtype == np.float32
    assert np.array_equal(field.frames(), dense)
    for k in (0, 7):
        f = field.frame(k)
        assert f.shape == (16, 10, 12, 3) and f.dtype == np.float32 and np.array_equal(f, dense[k])
    h = field.frame(3, np.float16)
    assert h.dtype == np.float16 and np.array_equal(h, dense[3].astype(np.float16))
    with pytest.raises(IndexError, match=r"frame 8 is outside \[0, 8\)"):
        field.frame(8)
    with pytest.raises(IndexError):
        field.frame(-1)
    with pytest.raises(ValueError, match="float32 or float16"):
        field.frame(0, np.int32)


def test_sample_shapes(field):
    pts = random_points(60)
    flat = field.sample(1.25, pts)
    assert flat.shape == (60, 3) and flat.dtype == np.float32
    assert np.array_equal(field.sample(1.25, pts.reshape(3, 4, 5, 3)), flat.reshape(3, 4, 5, 3))
    assert np.array_equal(field.sample(1.25, pts[7]), flat[7])
    # float64 points are converted (rounded to the float32 the ABI takes), lists read as floats.
    assert np.array_equal(field.sample(1.25, pts.astype(np.float64)), flat)
    assert np.array_equal(field.sample(1.25, pts.tolist()), flat)
    assert field.sample(0.0, np.zeros((0, 3))).shape == (0, 3)
    assert np.array_equal(field.sample(1.25 + 8 * 5, pts), flat)


@pytest.mark.parametrize("shape", [(4,), (5, 2), (2, 3, 4), ()])
def test_sample_refuses_wrong_shapes(field, shape):
    with pytest.raises(ValueError, match=r"points: expected shape \(\.\.\., 3\), got"):
        field.sample(0.0, np.zeros(shape, np.float32))


def test_sample_refuses_non_finite_time(field):
    with pytest.raises(loopfield.Error, match=r"time nan is not finite"):
        field.sample(float("nan"), np.zeros((1, 3)))
    with pytest.raises(loopfield.Error, match=r"time inf is not finite"):
        field.sample(float("inf"), np.zeros((1, 3)))


@pytest.mark.parametrize("axis, name", [(0, "frames"), (1, "nz"), (2, "ny"), (3, "nx")])
def test_an_axis_past_int_max_is_refused_before_any_copy(axis, name):
    # A zero-stride view: 2^31 entries along one axis without the memory (a copy would need 24 GiB).
    shape = [1, 1, 1, 1, 3]
    shape[axis] = 2**31
    huge = np.lib.stride_tricks.as_strided(np.zeros(3, np.float32), shape=shape, strides=(0, 0, 0, 0, 4))
    message = rf"frames: axis {axis} \({name}\) has 2147483648 entries, more than 2147483647"
    with pytest.raises(loopfield.Error, match=message):
        loopfield.bake(huge)
    with pytest.raises(loopfield.Error, match=message):
        loopfield.encode(huge)
    with pytest.raises(loopfield.Error, match=message.replace("frames:", "input:", 1)):
        loopfield.metrics(make_frames(), huge)


@pytest.mark.parametrize("shape", [(14, 16, 10, 12), (14, 16, 10, 12, 2), (16, 10, 12, 3), (1, 2, 3, 4, 5, 3)])
def test_bake_refuses_wrong_shapes(shape):
    with pytest.raises(ValueError, match=r"frames: expected shape \(F, nz, ny, nx, 3\), got \(" +
                       ", ".join(map(str, shape))):
        bake(np.zeros(shape, np.float32))


def test_bake_converts_dtypes(frames):
    a = bake(frames)
    b = bake(frames.astype(np.float64))
    assert a.to_bytes() == b.to_bytes()


def test_bake_refusals(frames):
    with pytest.raises(loopfield.Error, match="the input has 9 frames; from start 0 a loop of K = 8 with a seam "
                                              "blend of 5 needs at least 13"):
        bake(frames[:9])
    with pytest.raises(loopfield.Error, match="needs 11 input frames"):  # the paper's loop: n + K - 1
        bake(frames[:9], overlap="average", fill="nearest", seam_blend=0, step=1.0)
    with pytest.raises(ValueError, match="schedule"):
        bake(frames, schedule="spiral")
    with pytest.raises(ValueError, match="fill"):
        bake(frames, fill="everything")
    with pytest.raises(ValueError, match="flowline: expected shape \\(points, 3\\)"):
        bake(frames, flowline=[1, 2, 3])
    with pytest.raises(ValueError, match="codec"):
        bake(frames, codec="jpeg")
    with pytest.raises(ValueError, match="tolerance"):
        bake(frames, codec="pred", tolerance=0.0)
    with pytest.raises(ValueError, match="border"):
        bake(frames, border="wrap")
    with pytest.raises(ValueError, match="origin"):
        bake(frames, origin=(0, 0))
    nan = frames.copy()
    nan[5, 1, 1, 1, 0] = np.nan
    with pytest.raises(ValueError, match="frame 5"):
        bake(nan)


def test_bake_chooses_from_the_frames(frames):
    rng = np.random.default_rng(3)
    noise = rng.uniform(-1, 1, (30,) + frames.shape[1:]).astype(np.float32)
    planted = noise.copy()
    planted[7 + 8] = planted[7]  # start 7, K = 8: the simple loop closes exactly there
    out = loopfield.bake_frames(planted, schedule="simple", loop=8, start="auto", **PLACE)
    np.testing.assert_array_equal(out, planted[7:15])
    periodic = np.concatenate([noise[:9]] * 3)  # K = 9 closes every loop; the earliest start wins
    out = loopfield.bake_frames(periodic, schedule="simple", loop=(6, 12), start="auto", **PLACE)
    np.testing.assert_array_equal(out, periodic[:9])
    out = loopfield.bake_frames(frames, **BAKE, flowline=FLOWLINE, phase="flow", placement="adaptive", **PLACE)
    assert out.shape == (8,) + frames.shape[1:] and np.isfinite(out).all()
    auto = loopfield.bake_frames(frames, loop=8, blocks=4, block_size=0, flowline="auto", **PLACE)
    assert auto.shape == (8,) + frames.shape[1:] and np.isfinite(auto).all()
    with pytest.raises(ValueError, match="start: 'later' is not a frame or 'auto'"):
        loopfield.bake_frames(frames, start="later", **PLACE)
    with pytest.raises(ValueError, match="a search range is \\(MIN, MAX\\), got 3 values"):
        loopfield.bake_frames(frames, loop=(4, 5, 6), **PLACE)
    with pytest.raises(ValueError, match="phase: 'spiral'"):
        loopfield.bake_frames(frames, phase="spiral", **PLACE)
    with pytest.raises(ValueError, match="flowline: a string must be 'auto'"):
        loopfield.bake_frames(frames, flowline="up", **PLACE)


def test_load_frames_reads_any_input(frames, tmp_path):
    path = tmp_path / "in.npy"
    np.save(path, frames)
    loaded, placement = loopfield.load_frames(path, voxel_size=0.1, origin=(0.4, 1.5, 3), fps=30)
    np.testing.assert_array_equal(loaded, frames)
    assert placement == dict(origin=(0.4, 1.5, 3.0), voxel_size=0.1, fps=30.0)
    shift = np.array([0.4, 1.5, 3]) - GRID["origin"]  # the line moved with the grid
    field = loopfield.bake(loaded, **placement, **BAKE, flowline=FLOWLINE + shift, codec="raw")
    assert field.fps == 30.0
    field.save(tmp_path / "loop.lfld")  # path-like, as open() takes
    again, _ = loopfield.load_frames(tmp_path / "loop.lfld")  # an asset is an input too: its frames decoded
    assert again.shape == (8,) + frames.shape[1:]
    with pytest.raises(ValueError, match="unknown input format 'txt'"):
        loopfield.load_frames(tmp_path / "notes.txt")
    with pytest.raises(ValueError, match="cannot open"):
        loopfield.load_frames(tmp_path / "missing.npy")


def test_files_the_system_refuses_are_os_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        loopfield.open(tmp_path / "missing.lfld")
    with pytest.raises(IsADirectoryError):
        loopfield.open(tmp_path)
    (tmp_path / "bad.lfld").write_bytes(b"not an asset")
    with pytest.raises(ValueError, match="bad.lfld"):
        loopfield.open(tmp_path / "bad.lfld")


def test_progress_and_cancel(frames):
    seen = []
    bake(frames, progress=lambda done, total: seen.append((done, total)))
    assert seen == [(d, 8) for d in range(1, 9)]
    with pytest.raises(loopfield.Cancelled):
        bake(frames, progress=lambda done, total: done == 2)
    with pytest.raises(ZeroDivisionError):
        bake(frames, progress=lambda done, total: 1 / 0)
    with pytest.raises(loopfield.Cancelled):
        loopfield.bake_frames(frames, flowline=FLOWLINE, **BAKE, **PLACE, progress=lambda d, t: True)


def test_save_and_open(field, tmp_path):
    path = tmp_path / "loop.lfld"
    field.save(str(path))
    data = path.read_bytes()
    assert data == field.to_bytes()
    for source in (str(path), path, data, bytearray(data), memoryview(data)):
        g = loopfield.open(source)
        assert g.to_bytes() == data
    pts = random_points(100)
    assert np.array_equal(loopfield.open(path).sample(2.0, pts), field.sample(2.0, pts))
    z = loopfield.open(data, border="zero")
    assert z.border == "zero"
    assert np.array_equal(z.sample(0.0, [[99.0, 99.0, 99.0]]), np.zeros((1, 3), np.float32))
    with pytest.raises(FileNotFoundError, match="missing.lfld") as missing:
        loopfield.open(tmp_path / "missing.lfld")
    assert missing.value.errno == errno.ENOENT and missing.value.filename == str(tmp_path / "missing.lfld")
    # The system's own reason, not a guess: a path through a regular file is not a directory.
    with pytest.raises(NotADirectoryError) as through_a_file:
        loopfield.open(path / "inside.lfld")
    assert through_a_file.value.errno == errno.ENOTDIR
    garbage = tmp_path / "garbage.lfld"
    garbage.write_bytes(b"\0" * 4096)
    with pytest.raises(loopfield.Error, match="garbage.lfld"):  # it opens: the asset is at fault, not I/O
        loopfield.open(garbage)
    with pytest.raises(ValueError):
        loopfield.open(data[: len(data) // 2])
    with pytest.raises(ValueError):
        loopfield.open(b"")
    with pytest.raises(ValueError):
        field.save(str(tmp_path / "no" / "such" / "dir.lfld"))
    assert not os.path.exists(tmp_path / "no")


def test_encode(frames):
    looped = loopfield.bake_frames(frames, flowline=FLOWLINE, **BAKE, **PLACE)
    f = loopfield.encode(looped, codec="pred", tolerance=0.01, brick=8, **PLACE)
    assert f.codec == "pred" and f.tolerance == 0.01 and 0 <= f.max_rel_error <= 0.01
    err = np.linalg.norm(f.frames() - looped, axis=-1).max() / f.max_speed
    assert err <= 0.01 * (1 + 1e-6)


def test_a_player_gives_the_frames_of_the_field_in_any_order(frames):
    looped = loopfield.bake_frames(frames, flowline=FLOWLINE, **BAKE, **PLACE)
    f = loopfield.encode(looped, codec="pred", tolerance=0.01, brick=8, frames_per_group=8, **PLACE)
    player = f.player()
    assert isinstance(player, loopfield.FramePlayer) and player.kept_bytes == 0
    K = f.frame_count
    order = list(range(K)) + list(range(K)) + [5, 2, 2, K - 1, 0, 6]  # twice round the loop, then jumps
    for k in order:
        assert np.array_equal(player.frame(k), f.frame(k)), k
    assert np.array_equal(player.frame(4, np.float16), f.frame(4, np.float16))
    player.frame(1)
    assert player.kept_bytes > 0  # what frame 2 on is predicted from
    assert np.array_equal(np.stack([f.frame(k) for k in range(K)]), f.frames())  # frames() plays in order
    with pytest.raises(IndexError, match=rf"frame {K} is outside \[0, {K}\)"):
        player.frame(K)
    with pytest.raises(TypeError, match="dtype"):
        player.frame(0, "nonsense")
    # Threads take turns on one player and still get the field's frames.
    results = {}
    threads = [threading.Thread(target=lambda i=i: results.update({i: [player.frame((i + k) % K) for k in range(K)]}))
               for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in range(3):
        for k in range(K):
            assert np.array_equal(results[i][k], f.frame((i + k) % K))


def test_metrics(field, frames):
    looped = loopfield.bake_frames(frames, flowline=FLOWLINE, **BAKE, **PLACE)
    a = loopfield.metrics(field, frames, count=11)
    b = loopfield.metrics(looped, frames, count=11, **PLACE)
    assert a.as_dict() == b.as_dict()
    simple = loopfield.bake_frames(frames, schedule="simple", loop=8, **PLACE)
    s = loopfield.metrics(simple, frames, count=8, **PLACE)
    assert s.seam_ratio > a.seam_ratio and s.seam_excess > a.seam_excess
    assert a.seam_excess > 0 and a.step_prominence > 0 and a.detail > 0 and a.high_k > 0
    assert a.input_step_rms_max >= a.input_step_rms_median > 0
    assert {"seam_excess", "step_prominence", "detail", "high_k", "input_step_rms_max"} <= a.as_dict().keys()
    assert " seam_excess=" in repr(a) and " high_k=" in repr(a)
    # Projected, no voxel has more divergence than the input's, at the faces or off them; and the
    # faces' conditions are the projection's, named.
    for faces in ("keep", "open", "closed,closed,closed,closed,closed,open"):
        projected = loopfield.bake_frames(frames, flowline=FLOWLINE, project=True, project_faces=faces, **BAKE, **PLACE)
        m = loopfield.metrics(projected, frames, count=11, **PLACE)
        assert m.divergence_interior_ratio < 0.01 and m.divergence_faces_ratio < 0.01, faces
    assert a.divergence_interior_ratio > 0.01 and a.divergence_faces_ratio > 0.01
    with pytest.raises(loopfield.Error, match="face condition 'shut' is not keep, open or closed"):
        loopfield.bake_frames(frames, flowline=FLOWLINE, project=True, project_faces="shut", **BAKE, **PLACE)
    own = loopfield.metrics(frames, frames, periodic=False, **PLACE)
    assert own.energy_retention == pytest.approx(1.0)
    # The input against itself as a plain sequence: the second list's ratios are exactly 1.
    assert (own.seam_excess, own.step_prominence, own.detail, own.high_k, own.divergence_ratio) == (1, 1, 1, 1, 1)
    with pytest.raises(ValueError, match="input: expected shape"):
        loopfield.metrics(field, frames[0])
    with pytest.raises(ValueError, match="grid"):
        loopfield.metrics(field, make_frames(dims=(6, 5, 8)))
    with pytest.raises(loopfield.Error, match=r"frames \[10, 21\) are outside the 14 frames"):
        loopfield.metrics(field, frames, start=10, count=11)
    # A field is measured on its own grid: a placement that agrees is accepted, one that differs refused.
    assert loopfield.metrics(field, frames, count=11, **PLACE).as_dict() == a.as_dict()
    with pytest.raises(loopfield.Error, match=r"metrics: origin differs from the field's"):
        loopfield.metrics(field, frames, count=11, origin=(0.0, 0.0, 0.0))
    with pytest.raises(loopfield.Error, match=r"metrics: voxel_size 0\.200000 differs from the field's"):
        loopfield.metrics(field, frames, count=11, voxel_size=0.2)
    with pytest.raises(loopfield.Error, match=r"origin: expected 3 values"):
        loopfield.metrics(frames, frames, origin=(0.0, 0.0))


def test_concurrent_python_sampling_equals_single_threaded(field):
    pts = random_points(50000, seed=3)
    times = [0.5, 2.25, 6.75, -1.5]
    ref = {t: field.sample(t, pts) for t in times}
    bad = []

    def worker(w):
        for t in times[w:] + times[:w]:
            if not np.array_equal(field.sample(t, pts), ref[t]):
                bad.append((w, t))
    threads = [threading.Thread(target=worker, args=(w % 4,)) for w in range(6)]
    [t.start() for t in threads]
    [t.join() for t in threads]
    assert bad == []


def test_flame_returns_the_frames_a_notebook_shows_and_its_measures(field, frames):
    K = field.frame_count
    r = loopfield.flame(field, input=frames, periods=2, min_height=64, threads=1)
    assert r["frames"].dtype == np.uint8 and r["frames"].ndim == 4 and r["frames"].shape[3] == 3
    assert r["frames"].shape[0] == 2 * K and r["first"] == K
    assert r["frames"].shape[1] >= 64 and r["frames"].shape[1] % GRID["dims"][2] == 0
    assert r["input_frames"].shape[0] == len(frames) - K
    assert r["frames"].max() > 0, "the flame shows"
    m = r["metrics"]
    assert set(m) == {"flame_jerk_prominence", "flame_worst_frame", "flame_seam_jerk", "flame_brightness_drift",
                      "flame_height_drift", "flame_jerk_median", "input_flame_jerk_median"}
    assert m["flame_jerk_prominence"] > 0 and 1 <= m["flame_worst_frame"] <= 2 * K - 2
    assert r["input_metrics"]["flame_jerk_median"] == 1.0
    (centre, radius, height) = r["emitter"]
    assert radius == pytest.approx(0.5 * 6 * 0.1) and height == 0.0, "half a block side, from the provenance"
    assert centre == pytest.approx(tuple(FLOWLINE[0]))
    # Deterministic, and the same from the Field's frames given as an array.
    again = loopfield.flame(field.frames(), periods=2, min_height=64, threads=2, fps=field.fps, emitter=centre,
                            emitter_radius=radius, **PLACE)
    assert np.array_equal(again["frames"], r["frames"])


def test_flame_refuses_bad_arguments_naming_them(field, frames):
    with pytest.raises(ValueError, match="axis is 'w'"):
        loopfield.flame(field, axis="w")
    with pytest.raises(ValueError, match="periods is 0"):
        loopfield.flame(field, periods=0)
    with pytest.raises(ValueError, match="cooling is -1"):
        loopfield.flame(field, cooling=-1.0)
    with pytest.raises(ValueError, match="holds no voxel centre"):
        loopfield.flame(field, emitter=(50.0, 50.0, 50.0), emitter_radius=0.1)
    with pytest.raises(ValueError, match="warms up for K = 8"):
        loopfield.flame(field, input=frames[:10])
    with pytest.raises(ValueError, match="emitter_radius is -1"):
        loopfield.flame(field, emitter_radius=-1.0)
    with pytest.raises(ValueError, match="leave origin, voxel_size and fps out"):
        loopfield.flame(field, voxel_size=0.5)


def _main_thread_ran_during(work):
    """True if this thread executed Python while work() was inside its C++ call.

    The switch interval is raised so far that the interpreter never takes the GIL from a
    thread by itself: it changes hands only when a thread gives it up. This thread gives it
    up on every iteration (time.sleep(0)) and counts; the worker reads the count just
    before and just after its call. If the call held the GIL, no iteration can fall between
    the two reads; if it released it, this thread, waiting for the GIL, runs at once.
    No clock is involved."""
    counter = [0]
    seen = []
    done = threading.Event()

    def run():
        before = counter[0]
        work()
        seen.append(counter[0] - before)
        done.set()

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1000.0)
    try:
        t = threading.Thread(target=run)
        t.start()
        while not done.is_set():
            counter[0] += 1
            time.sleep(0)
        t.join()
    finally:
        sys.setswitchinterval(interval)
    return seen[0] > 0


def test_gil_is_released_for_batch_sampling(field):
    pts = random_points(1_500_000, seed=5)
    assert _main_thread_ran_during(lambda: field.sample(0.5, pts))


def test_gil_is_released_for_bake():
    frames = make_frames(count=14, dims=(48, 40, 64))
    assert _main_thread_ran_during(
        lambda: loopfield.bake(frames, flowline=[[24.0, 20.0, 1.0], [24.0, 20.0, 63.0]], loop=8, blocks=4, block_size=20,
                               threads=1))


def test_type_stubs_match_the_module():
    """_loopfield.pyi declares exactly the module's public functions and classes, and each
    class's public members; the keyword arguments of the functions match too."""
    import ast
    import inspect
    stub_path = os.path.join(os.path.dirname(loopfield.__file__), "_loopfield.pyi")
    tree = ast.parse(open(stub_path).read())
    ext = loopfield._loopfield
    public = {n for n in dir(ext) if not n.startswith("_")}
    declared = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            declared[node.name] = node
        elif isinstance(node, ast.ClassDef):
            declared[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            declared[node.target.id] = node
    stubbed = {n for n in declared if not n.startswith("_") and n not in ("ArrayLike", "Input", "Progress")}
    assert stubbed == public
    for name, node in declared.items():
        if isinstance(node, ast.ClassDef) and name not in ("Error", "Cancelled", "CoverageWarning"):  # inherited members
            members = {m.name for m in node.body if isinstance(m, ast.FunctionDef) and not m.name.startswith("_")}
            members |= {m.target.id for m in node.body if isinstance(m, ast.AnnAssign)}
            runtime = {m for m in dir(getattr(ext, name)) if not m.startswith("_")}
            assert members == runtime, name
        elif isinstance(node, ast.FunctionDef):
            stub_kw = [a.arg for a in node.args.args + node.args.kwonlyargs]
            doc = getattr(ext, name).__doc__  # pybind11 signature line: name(a: ..., *, b: ... = ...)
            # The first line names each parameter as "name: type" after "(", ", " or "*, ".
            signature = doc.splitlines()[0]
            assert signature.startswith(name + "("), (name, signature)
            documented = re.findall(r"(?:^[^(]*\(|, )(?:\*, )?(\w+):", signature)
            assert documented == stub_kw, (name, documented, stub_kw)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="ELF dynamic symbols")
def test_extension_exports_only_its_init():
    import shutil
    import subprocess
    if not shutil.which("nm"):
        pytest.skip("nm not installed")
    out = subprocess.run(["nm", "-D", "--defined-only", loopfield._loopfield.__file__], check=True,
                         capture_output=True, text=True).stdout
    assert [line.split()[-1] for line in out.splitlines()] == ["PyInit__loopfield"]
