"""The loopfield Loop add-on inside Blender, headless: Blender's own Mantaflow makes a small fire,
the add-on (installed from its zip) bakes it, and the loop is checked as an artist would use it:
the asset's and each looped grid's measures, the Volume that repeats, a Cycles render at the loop
point; the bake's refusals and cancelling; and, in Blender's window on a virtual display, the modal
bake that Esc cancels. Skipped where Blender (or Xvfb, for the window) is not installed."""
import importlib.util
import json
import os
import shutil
import subprocess
import sys

import pytest

BLENDER = shutil.which("blender")
pytestmark = pytest.mark.skipif(BLENDER is None, reason="Blender is not installed (Debian: apt-get install blender)")

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
K = 20  # the loop baked from the 60-frame fire
CHANNELS = ("density", "temperature", "flame")


def run_blender(blend, script, args, home, timeout, window=False):
    """Blender in the background on `blend` (or a new scene) running `script` with `args`, its user
    folders in `home`, so the add-on installs there; with `window`, Blender with its window on a
    virtual display (Xvfb), events simulated by the script."""
    env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(home, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(home, "config"))
    env.pop("PYTHONPATH", None)  # Blender's Python finds loopfield only as an artist's would: the preferences
    mode = (["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", BLENDER, "--enable-event-simulate"] if window
            else [BLENDER, "-b"])
    command = mode + ["--factory-startup", "-noaudio", "--python-exit-code", "1"] + ([blend] if blend else [])
    done = subprocess.run(command + ["--python", os.path.join(HERE, script), "--"] + args, env=env,
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    return done.stdout


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    return tmp_path_factory.mktemp("blender")


@pytest.fixture(scope="module")
def fire(work):
    """A 24 x 24 x 48 Mantaflow fire of 60 frames: the saved scene and its cache folder."""
    blend, cache = str(work / "fire.blend"), str(work / "fire_cache")
    out = run_blender(None, "make_cache.py", [blend, cache, "48", "60"], str(work / "home"), timeout=600)
    print(out.splitlines()[-3:])
    return blend, cache


@pytest.fixture(scope="module")
def addon(work):
    """The add-on's zip, and a folder that holds only the loopfield package under test (Blender's
    Python keeps its own NumPy)."""
    spec = importlib.util.spec_from_file_location("package", os.path.join(ROOT, "samples", "blender", "package.py"))
    package = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(package)
    zip_path = package.package(str(work / "loopfield_loop.zip"))
    import loopfield
    modules = work / "modules"
    modules.mkdir()
    os.symlink(os.path.dirname(loopfield.__file__), modules / "loopfield")
    return zip_path, str(modules)


def drive(work, fire, addon, mode, script="run_addon.py", window=False, **extra):
    blend, _ = fire
    out_dir = work / ("out_" + mode)
    config = dict(addon_zip=addon[0], module_path=addon[1], out_dir=str(out_dir), mode=mode, loop=K,
                  results=str(work / (mode + ".json")), **extra)
    path = work / (mode + "_config.json")
    path.write_text(json.dumps(config))
    run_blender(blend, script, [str(path)], str(work / "home"), timeout=900, window=window)
    return json.loads(open(config["results"]).read())


@pytest.fixture(scope="module")
def baked(work, fire, addon):
    return drive(work, fire, addon, "bake")


def test_the_addon_bakes_the_cache_into_an_asset_and_a_looped_vdb_sequence(baked):
    assert baked["plan_error"] is None and baked["bake_error"] is None, baked
    plan = baked["plan_text"]
    assert "Reads frames" in plan and "of the kinetic energy" in plan and "Memory" in plan and "reading the cache about" in plan
    assert baked["field"]["frames"] == K and baked["field"]["max_rel_error"] <= 0.01
    assert baked["vdb_files"] == ["loop.%04d.vdb" % t for t in range(K)]
    assert set(baked["vdb_grids"]) == {"vel"} | set(CHANNELS)
    assert baked["engine_files"] == {"vf": K, "fga": K}  # Unity and Unreal files, asked for in the panel


def test_the_velocity_and_every_looped_grid_meet_the_loops_targets(baked):
    """Seam excess <= 1.05 and step prominence <= 1.1 of the input's, for the asset's velocity and
    for density, temperature and flame (each a scalar measured alone); no grid goes below 0."""
    m = baked["measures"]
    print(json.dumps(m, indent=1))
    for name in ("velocity",) + CHANNELS:
        assert m[name]["seam_excess"] <= 1.05, (name, m[name])
        assert m[name]["step_prominence"] <= 1.1, (name, m[name])
    for name in CHANNELS:
        assert m[name]["frames"] == K
        assert m[name]["input_min"] >= 0.0 and m[name]["min"] >= 0.0, (name, m[name])
    assert m["grid_named_same"] and "speed" in m["grid_missing_error"], m


def test_the_loop_plays_as_a_repeating_volume_and_renders_as_smoke_at_the_loop_point(baked):
    v = baked["volume"]
    assert v["is_sequence"] and v["sequence_mode"] == "REPEAT" and v["frame_duration"] == K
    assert v["location"] == pytest.approx(v["offset"])  # where the domain's cache sits in the scene
    r = baked["render"]
    assert r["frame_file"] == "loop.0000.vdb"  # scene frame start + K shows the loop's first frame again
    assert 0.02 < r["lit"] < 0.9 and r["mean"] > 0.01, r  # smoke and fire over the black world
    assert os.path.getsize(r["path"]) > 0


def test_bad_caches_and_a_cancelled_bake_are_reported_and_leave_nothing(work, fire, addon):
    _, cache = fire
    empty = work / "empty_cache"
    empty.mkdir()
    gap = work / "gap_cache"
    shutil.copytree(cache, gap)
    os.remove(gap / "data" / "fluid_data_0030.vdb")
    r = drive(work, fire, addon, "errors", empty_cache=str(empty), gap_cache=str(gap))
    print(json.dumps(r, indent=1))
    assert r["cancel"] is None and r["cancel_left"] is None  # cancelled after 3 frames: no file, no folder
    assert "a loop of K = 500" in r["too_short"] and "needs at least" in r["too_short"], r["too_short"]
    assert "60 frames (1-60)" in r["too_short"] and "a loop of K = 500" in r["too_short_plan"]
    assert "bake more frames of the fluid, or make K shorter" in r["too_short"]
    assert "the domain has no baked cache in %s" % (empty / "data") in r["empty_cache"], r["empty_cache"]
    assert "has a gap: frame 30 missing between 1 and 60" in r["gap_cache"], r["gap_cache"]
    for case in ("empty_cache", "gap_cache"):  # the panel shows the operator's words
        assert r[case + "_panel"] in r[case]


@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed (Debian: apt-get install xvfb)")
def test_in_blenders_window_esc_cancels_the_modal_bake_and_a_second_runs_to_its_end(work, fire, addon):
    """Bake Loop invoked as from the panel runs modal, the bake in the background (the button greyed
    meanwhile); Esc cancels it with nothing written; a second bake ends with the loop in the scene."""
    r = drive(work, fire, addon, "modal", script="run_modal.py", window=True)
    print(json.dumps({k: v for k, v in r.items() if k != "vdb_files"}, indent=1))
    assert "error" not in r, r["error"]
    assert r["first"] == ["RUNNING_MODAL"] and r["baking_while_running"] and not r["poll_while_running"]
    assert r["cancel_ended"] and r["cancel_left"] is None  # no file, no folder
    assert r["cancel_outcome"][0] == "WARNING" and "cancelled after" in r["cancel_outcome"][1], r["cancel_outcome"]
    assert r["second"] == ["RUNNING_MODAL"] and r["finish_ended"]
    assert r["finish_outcome"][0] == "INFO" and "Baked a loop of %d frames" % K in r["finish_outcome"][1]
    assert r["vdb_files"] == ["loop.%04d.vdb" % k for k in range(K)] and r["asset"] and r["volume"]
