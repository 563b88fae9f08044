"""loopfield Loop: bake a Blender smoke or fire cache into a seamless loop, for engines and for Blender.

On a Gas domain's Physics > Fluid panel, the Loop section plans and bakes a loop of the domain's
OpenVDB cache with the loopfield Python module: the engine asset (.lfld) and a looped OpenVDB
sequence, density, temperature and flame looped with the velocity, shown as a Volume that repeats.
"""
bl_info = {
    "name": "loopfield Loop",
    "author": "loopfield authors",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties > Physics > Fluid > Loop",
    "description": "Bake a smoke or fire cache into a seamless loop (the .lfld engine asset and a looped VDB sequence)",
    "category": "Physics",
}

from . import operators, panel, settings  # noqa: E402  (bl_info first, as Blender reads it)


def register():
    import bpy
    settings.register()
    for c in operators.classes + panel.classes:
        bpy.utils.register_class(c)


def unregister():
    import bpy
    for c in reversed(operators.classes + panel.classes):
        bpy.utils.unregister_class(c)
    settings.unregister()
