"""Makes a small Mantaflow fire with Blender itself and saves the scene beside its cache.

blender -b --factory-startup -noaudio --python-exit-code 1 --python make_cache.py -- SCENE.blend CACHE_DIR RES FRAMES [FLOW]

A 1 x 1 x 2 Gas domain (RES voxels along z), a sphere at its bottom emitting FLOW (BOTH: smoke and
fire, the default; SMOKE; FIRE), baked to an OpenVDB cache of FRAMES frames.
"""
import os
import sys
import time

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
blend, cache_dir, resolution, frames = args[:4]
resolution, frames = int(resolution), int(frames)
flow_type = args[4] if len(args) > 4 else "BOTH"

scene = bpy.context.scene
for obj in list(bpy.data.objects):
    bpy.data.objects.remove(obj, do_unlink=True)
scene.frame_start, scene.frame_end = 1, frames

bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.3, -0.2, 1.0))
domain = bpy.context.active_object
domain.name = "Fire Domain"
domain.scale = (1, 1, 2)
bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
settings = domain.modifiers.new("Fluid", 'FLUID')
settings.fluid_type = 'DOMAIN'
ds = settings.domain_settings
ds.domain_type = 'GAS'
ds.resolution_max = resolution
ds.cache_type = 'ALL'
ds.cache_data_format = 'OPENVDB'
ds.cache_directory = cache_dir
ds.cache_frame_start, ds.cache_frame_end = 1, frames
ds.use_adaptive_domain = False

bpy.ops.mesh.primitive_uv_sphere_add(radius=0.15, location=(0.3, -0.2, 0.25))
emitter = bpy.context.active_object
emitter.name = "Emitter"
flow = emitter.modifiers.new("Fluid", 'FLUID')
flow.fluid_type = 'FLOW'
flow.flow_settings.flow_type = flow_type
flow.flow_settings.flow_behavior = 'INFLOW'
flow.flow_settings.surface_distance = 1.0

# Blender 3.4: the first scene update after adding fluid objects can leave Mantaflow's Python error
# set, and every operator after it would fail; evaluating once clears it.
try:
    bpy.context.view_layer.update()
except SystemError:
    pass
bpy.context.view_layer.objects.active = domain
began = time.time()
bpy.ops.fluid.bake_all()
baked = sorted(os.listdir(os.path.join(cache_dir, "data")))
print("make_cache: %d files in %.1f s" % (len(baked), time.time() - began))
if len(baked) != frames:
    raise SystemExit("make_cache: Mantaflow wrote %d of %d frames" % (len(baked), frames))
bpy.ops.wm.save_as_mainfile(filepath=blend)
