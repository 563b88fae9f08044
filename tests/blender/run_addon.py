"""Drives the loopfield Loop add-on inside Blender on a scene make_cache.py saved, and writes what
it found as JSON for test_blender_addon.py to judge.

blender -b SCENE.blend --factory-startup -noaudio --python-exit-code 1 --python run_addon.py -- CONFIG.json

CONFIG: addon_zip, module_path (a folder holding the loopfield package), out_dir, results (the
JSON written), mode ("bake" or "errors"), loop, and for "errors" empty_cache and gap_cache folders.
"""
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import addon_setup  # noqa: E402

config = json.load(open(sys.argv[sys.argv.index("--") + 1]))
results = {}
domain_obj, settings, ds = addon_setup.install(config)
import loopfield_loop  # noqa: E402  (installed just now)


def operator_error(call):
    """The message an operator reported as an error (Blender raises it as RuntimeError), or None."""
    try:
        call()
        return None
    except RuntimeError as e:
        return str(e)


def as_vectors(scalars):
    """A scalar channel (F, nz, ny, nx) as vectors (s, 0, 0): each step's norm is |ds|, so the
    seam excess and step prominence are the scalar's own."""
    import numpy as np
    v = np.zeros(scalars.shape + (3,), np.float32)
    v[..., 0] = scalars
    return v


def measure(loopfield, field, plan):
    start, count = plan["plan"]["start"], plan["plan"]["frames_needed"] - plan["plan"]["start"]
    velocity, _ = loopfield.load_frames(ds_cache.data_dir, mantaflow_time_scale=ds.time_scale)
    m = {"velocity": loopfield.metrics(field, velocity, start=start, count=count).as_dict()}
    keep = {"voxel_size": field.voxel_size, "origin": field.origin, "start": start, "count": count}
    for name in settings.channels():
        looped = loopfield.load_channel(config["out_dir"] + "/Fire_Domain_vdb", name)
        cached = loopfield.load_channel(ds_cache.data_dir, name)
        metrics = loopfield.metrics(as_vectors(looped), as_vectors(cached), **keep).as_dict()
        m[name] = {k: metrics[k] for k in ("seam_excess", "step_prominence", "seam_ratio")}
        m[name]["min"] = float(looped.min())
        m[name]["input_min"] = float(cached.min())
        m[name]["frames"] = int(looped.shape[0])
    # The velocity grid named, as load_frames takes it: the same frames; a grid not there is named.
    named = loopfield.load_channel(ds_cache.data_dir, "density", grid="velocity")
    m["grid_named_same"] = bool((named == loopfield.load_channel(ds_cache.data_dir, "density")).all())
    try:
        loopfield.load_channel(ds_cache.data_dir, "density", grid="speed")
        m["grid_missing_error"] = None
    except loopfield.Error as e:
        m["grid_missing_error"] = str(e)
    return m


def render_loop_point(loop_obj, path):
    """Cycles, 64 x 64, 8 samples, at the scene frame where the loop starts again; the pixels' mean
    brightness against the black world's."""
    from mathutils import Vector
    scene = bpy.context.scene
    scene.frame_set(scene.frame_start + config["loop"])
    corners = [domain_obj.matrix_world @ Vector(c) for c in domain_obj.bound_box]
    centre = sum(corners, Vector()) / 8.0
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(camera)
    camera.location = centre + Vector((0.0, -3.2, 0.0))
    camera.rotation_euler = (centre - camera.location).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = camera
    domain_obj.hide_render = True  # the loop is rendered, not Mantaflow's own volume
    bpy.data.objects["Emitter"].hide_render = True
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.use_nodes = False
    scene.world.color = (0.0, 0.0, 0.0)
    scene.render.engine = 'CYCLES'
    scene.cycles.device = 'CPU'
    scene.cycles.samples = config.get("samples", 8)
    scene.cycles.use_denoising = False
    scene.render.resolution_x = scene.render.resolution_y = config.get("resolution", 64)
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(path)
    pixels = list(image.pixels)
    rgb = [max(pixels[i:i + 3]) for i in range(0, len(pixels), 4)]
    shown = loop_obj.evaluated_get(bpy.context.evaluated_depsgraph_get()).data.grids.frame_filepath
    return {"path": path, "mean": sum(rgb) / len(rgb), "lit": sum(1 for v in rgb if v > 0.02) / len(rgb),
            "frame_file": os.path.basename(shown)}


if config["mode"] == "bake":
    ds_cache = loopfield_loop.domain.find_cache(ds)
    results["cache"] = ds_cache.describe()
    results["plan_error"] = operator_error(lambda: bpy.ops.loopfield.plan_loop())
    results["plan_text"] = settings.plan_text
    results["bake_error"] = operator_error(lambda: bpy.ops.loopfield.bake_loop('INVOKE_DEFAULT'))
    import loopfield  # found through the add-on's preferences, as the operators found it
    field = loopfield.open(os.path.join(config["out_dir"], "Fire_Domain.lfld"))
    plan = json.loads(field.provenance)
    results["provenance"] = plan
    results["field"] = {"frames": field.frame_count, "max_rel_error": field.max_rel_error}
    vdb_dir = os.path.join(config["out_dir"], "Fire_Domain_vdb")
    results["vdb_files"] = sorted(os.listdir(vdb_dir))
    results["engine_files"] = {f: len(os.listdir(os.path.join(config["out_dir"], "Fire_Domain_" + f))) for f in ("vf", "fga")}
    results["vdb_grids"] = [g["name"] for g in loopfield.list_vdb_grids(os.path.join(vdb_dir, "loop.0000.vdb"))]
    planned = loopfield.plan(ds_cache.data_dir, loop=settings.loop, start="auto", flowline="auto", block_size=0,
                             mantaflow_time_scale=ds.time_scale)
    results["measures"] = measure(loopfield, field, planned)
    loop_obj = bpy.data.objects["Fire Domain Loop"]
    results["volume"] = {"sequence_mode": loop_obj.data.sequence_mode, "frame_duration": loop_obj.data.frame_duration,
                         "is_sequence": loop_obj.data.is_sequence, "material": loop_obj.data.materials[0].name,
                         "location": list(loop_obj.location),
                         "offset": list(loopfield_loop.domain.cache_offset(domain_obj, ds))}
    results["render"] = render_loop_point(loop_obj, os.path.join(config["out_dir"], "loop_point.png"))
else:
    settings.loop = 8
    settings.unity_vf = settings.unreal_fga = False
    cancelled = os.path.join(config["out_dir"], "cancelled")
    settings.output_dir = cancelled
    results["cancel"] = operator_error(lambda: bpy.ops.loopfield.bake_loop(cancel_after=3))
    results["cancel_left"] = sorted(os.listdir(cancelled)) if os.path.isdir(cancelled) else None
    settings.loop = 500
    results["too_short"] = operator_error(lambda: bpy.ops.loopfield.bake_loop())
    results["too_short_plan"] = operator_error(lambda: bpy.ops.loopfield.plan_loop())
    settings.loop = 8
    for case in ("empty_cache", "gap_cache"):
        ds.cache_directory = config[case]
        results[case] = operator_error(lambda: bpy.ops.loopfield.bake_loop())
        try:
            loopfield_loop.domain.find_cache(ds)
        except loopfield_loop.cache.CacheError as e:
            results[case + "_panel"] = str(e)

json.dump(results, open(config["results"], "w"), indent=1)
