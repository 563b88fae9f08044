"""Bake Loop as an artist runs it, in Blender with its window (under Xvfb): the operator invoked in
the window's context runs modal with the bake in the background; Esc (simulated: Blender started
with --enable-event-simulate) cancels the first bake, a second runs to its end. Writes what it
found as JSON for test_blender_addon.py to judge.

blender --factory-startup --enable-event-simulate -noaudio SCENE.blend --python run_modal.py -- CONFIG.json

CONFIG: as run_addon.py's (addon_zip, module_path, out_dir, results, loop).
"""
import json
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import addon_setup  # noqa: E402

config = json.load(open(sys.argv[sys.argv.index("--") + 1]))
results = {}
domain_obj, settings, ds = addon_setup.install(config)
from loopfield_loop import operators  # noqa: E402  (installed just now)

window = bpy.context.window_manager.windows[0]
cancelled_dir = os.path.join(config["out_dir"], "cancelled")
finished_dir = os.path.join(config["out_dir"], "finished")
TIMEOUT = 300.0


def invoke(out_dir):
    settings.output_dir = out_dir
    area = max(window.screen.areas, key=lambda a: a.width * a.height)
    with bpy.context.temp_override(window=window, area=area, object=domain_obj, active_object=domain_obj):
        return sorted(bpy.ops.loopfield.bake_loop('INVOKE_DEFAULT'))


def steps():
    """The test, one step per timer call (yields the seconds until the next)."""
    results["first"] = invoke(cancelled_dir)
    results["baking_while_running"] = domain_obj.name in operators.baking
    results["poll_while_running"] = operators.LOOPFIELD_OT_bake_loop.poll(bpy.context)
    window.event_simulate(type='ESC', value='PRESS')
    window.event_simulate(type='ESC', value='RELEASE')
    start = time.monotonic()
    while domain_obj.name in operators.baking and time.monotonic() - start < TIMEOUT:
        yield 0.2
    results["cancel_ended"] = domain_obj.name not in operators.baking
    results["cancel_left"] = sorted(os.listdir(cancelled_dir)) if os.path.isdir(cancelled_dir) else None
    results["cancel_outcome"] = operators.outcomes.get(domain_obj.name)
    results["second"] = invoke(finished_dir)
    start = time.monotonic()
    while domain_obj.name in operators.baking and time.monotonic() - start < TIMEOUT:
        yield 0.2
    results["finish_ended"] = domain_obj.name not in operators.baking
    results["finish_outcome"] = operators.outcomes.get(domain_obj.name)
    vdb_dir = os.path.join(finished_dir, "Fire_Domain_vdb")
    results["vdb_files"] = sorted(os.listdir(vdb_dir)) if os.path.isdir(vdb_dir) else None
    results["asset"] = os.path.isfile(os.path.join(finished_dir, "Fire_Domain.lfld"))
    loop_obj = bpy.data.objects.get(domain_obj.name + " Loop")
    results["volume"] = loop_obj is not None and loop_obj.data.sequence_mode == 'REPEAT'


def run(step=steps()):
    try:
        return next(step)
    except StopIteration:
        pass
    except Exception as e:  # reported to the test, which fails on it
        results["error"] = repr(e)
    with open(config["results"], "w") as f:
        json.dump(results, f)
    bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(run, first_interval=0.5)
