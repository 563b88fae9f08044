"""The Python module and the C ABI, on the same input, agree to the bit: the same asset
bytes from a bake, the same samples, the same decoded frames, the same metrics."""
import ctypes as ct
import re

import numpy as np
import pytest

import lf_ctypes as lf
from lf_testdata import BAKE, FLOWLINE, GRID, make_frames, random_points
from test_capi_ctypes import asset_bytes, bake_options, check, encode_options, sample_batch, sequence

loopfield = pytest.importorskip("loopfield")

# The shared test data's blocks cover about 30 % of its flow's energy: bakes of it warn (test_scripting.py
# tests the warnings).
pytestmark = pytest.mark.filterwarnings("ignore::loopfield.CoverageWarning")


@pytest.mark.parametrize("codec", ["raw", "half", "quant8", "pred", "zfp4d"])
@pytest.mark.parametrize("schedule", ["staggered", "crossfade", "simple"])
def test_bake_and_sampling_agree_to_the_bit(lib, hv, frames, codec, schedule):
    from test_capi_ctypes import Handles
    handles = Handles(lib)
    try:
        s = sequence(lib, hv, handles, frames)
        kind = ["simple", "crossfade", "staggered"].index(schedule)
        f = handles.field()
        # Both with their defaults (bake_options starts from the paper's loop).
        o = bake_options(lib, schedule=kind, threads=2, overlap=lf.LF_OVERLAP_SMOOTH, fill=lf.LF_FILL_BLEND,
                         seam_blend=lf.LF_SEAM_BLEND_DEFAULT, step=lf.LF_STEP_FIT, keep_variance=1)
        e = encode_options(lib, codec, tolerance=0.004)
        check(lib, lib.lf_bake(s, ct.byref(o), ct.byref(e), ct.byref(f)))
        py = loopfield.bake(frames, schedule=schedule, flowline=FLOWLINE, **BAKE, origin=GRID["origin"],
                            voxel_size=GRID["voxel_size"], codec=codec, brick=8, frames_per_group=4,
                            **({} if codec in ("raw", "half") else dict(tolerance=0.004)),  # lossless: none
                            threads=1)
        assert py.to_bytes() == asset_bytes(lib, f)
        pts = random_points(3000, seed=11)
        for t in (0.0, 0.3, 4.5, 7.99, -2.25, 1234.5):
            assert np.array_equal(py.sample(t, pts), sample_batch(lib, f, t, pts))
        out = np.empty(frames[0].size, np.float32)
        for k in (0, 5):
            check(lib, lib.lf_field_decode_frame(f, k, lf.float_ptr(out), out.size))
            assert np.array_equal(py.frame(k).ravel(), out)
        decoded = handles.seq()
        check(lib, lib.lf_sequence_from_field(f, ct.byref(decoded)))
        m = lf.Metrics()
        m.size = ct.sizeof(m)
        used = 14 if schedule == "staggered" else (12 if schedule == "crossfade" else 8)
        check(lib, lib.lf_measure_loop(decoded, s, 0, used, 1, ct.byref(m)))
        pm = loopfield.metrics(py, frames, count=used)
        assert (pm.seam_ratio, pm.worst_step, pm.energy_retention, pm.divergence_ratio) == (
            m.seam_ratio, m.worst_step, m.energy_retention, m.divergence_ratio)
        assert (pm.seam_excess, pm.step_prominence, pm.detail, pm.high_k, pm.input_step_rms_max) == (
            m.seam_excess, m.step_prominence, m.detail, m.high_k, m.input_step_rms_max)
    finally:
        handles.close()


def test_the_module_defaults_are_the_c_abis(lib):
    # Both take their defaults from the core's structs (Grid, Sequence, SamplerOptions, BakeOptions).
    io = lf.InputOptions()
    check(lib, lib.lf_input_options_default(ct.byref(io)))
    fo = lf.FieldOptions(size=ct.sizeof(lf.FieldOptions))
    check(lib, lib.lf_field_options_default(ct.byref(fo)))
    bo = lf.BakeOptions()
    check(lib, lib.lf_bake_options_default(ct.byref(bo)))
    f = loopfield.encode(make_frames(count=8), codec="raw")
    assert f.origin == tuple(io.origin) and f.voxel_size == io.voxel_size and f.fps == io.fps
    assert f.border == ["clamp", "zero"][fo.border] == loopfield.open(f.to_bytes()).border
    # threads does not change the result, so its default is read from the signature ("threads: <type> = 0").
    eo = lf.EncodeOptions()
    check(lib, lib.lf_encode_options_default(ct.byref(eo)))
    for fn, threads in ((loopfield.bake, bo.threads), (loopfield.bake_frames, bo.threads), (loopfield.encode, eo.threads)):
        assert re.search(rf"[(,] threads: [^=]+ = {threads}[,)]", fn.__doc__.splitlines()[0]), fn.__name__
