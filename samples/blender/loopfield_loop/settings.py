"""The Loop settings a fluid domain carries (Object.loopfield_loop), and the add-on's preferences."""
import sys

import bpy

from .cache import CHANNELS


def is_curve(_settings, obj):
    return obj.type == 'CURVE'


class LoopSettings(bpy.types.PropertyGroup):
    loop: bpy.props.IntProperty(name="K", description="Frames in one period of the loop", default=60, min=2)
    auto_start: bpy.props.BoolProperty(
        name="Auto Start", default=True,
        description="Search the cache for the start frame whose loop matches best")
    start: bpy.props.IntProperty(name="Start", description="The cache frame the loop starts from", default=1)
    blocks: bpy.props.IntProperty(name="Blocks", description="Blocks along the flow line, each looping at its "
                                  "own time", default=50, min=1)
    flowline: bpy.props.EnumProperty(
        name="Flow Line", default='AUTO',
        items=[('AUTO', "Auto", "Up the centre of the flow's kinetic energy"),
               ('CURVE', "Curve", "A curve object drawn in the scene, in world space")])
    curve: bpy.props.PointerProperty(name="Curve", type=bpy.types.Object, poll=is_curve,
                                     description="The flow line: the curve's points in world space, in order")
    tolerance: bpy.props.FloatProperty(name="Tolerance", description="The asset's largest error, a share of the "
                                       "top speed", default=0.01, min=1e-5, max=0.5, subtype='FACTOR')
    output_dir: bpy.props.StringProperty(name="Output", description="Folder for NAME.lfld and the looped VDB "
                                         "sequence NAME_vdb/", default="//loop/", subtype='DIR_PATH')
    density: bpy.props.BoolProperty(name="Density", default=True, description="Loop the smoke's density too")
    temperature: bpy.props.BoolProperty(name="Temperature", default=True, description="Loop the heat too")
    flame: bpy.props.BoolProperty(name="Flame", default=True, description="Loop the fire too")
    unity_vf: bpy.props.BoolProperty(name="Unity .vf", default=False,
                                     description="Also write the loop as Unity VFX Graph vector fields, one per frame")
    unreal_fga: bpy.props.BoolProperty(name="Unreal .fga", default=False,
                                       description="Also write the loop as Unreal vector fields, one per frame "
                                       "(resampled to at most 128 voxels an axis)")
    plan_text: bpy.props.StringProperty(name="Plan", description="The last plan, one line per row", default="")

    def channels(self):
        return [name for name in CHANNELS if getattr(self, name)]


class LoopPreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    module_path: bpy.props.StringProperty(
        name="loopfield Module Folder", subtype='DIR_PATH', default="",
        description="A folder holding the loopfield Python package, when Blender's Python does not have it")

    def draw(self, _context):
        self.layout.prop(self, "module_path")


def add_module_path(context):
    """The preferences' module folder on sys.path, once."""
    addon = context.preferences.addons.get(__package__)
    path = bpy.path.abspath(addon.preferences.module_path) if addon and addon.preferences.module_path else ""
    if path and path not in sys.path:
        sys.path.insert(0, path)


classes = (LoopSettings, LoopPreferences)


def register():
    for c in classes:
        bpy.utils.register_class(c)
    bpy.types.Object.loopfield_loop = bpy.props.PointerProperty(type=LoopSettings)


def unregister():
    del bpy.types.Object.loopfield_loop
    for c in reversed(classes):
        bpy.utils.unregister_class(c)
