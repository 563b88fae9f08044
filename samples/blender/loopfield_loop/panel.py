"""The Loop section of a Gas domain's Physics > Fluid panel."""
import bpy

from . import domain
from .cache import CacheError


class LOOPFIELD_PT_loop(bpy.types.Panel):
    bl_label = "Loop"
    bl_idname = "LOOPFIELD_PT_loop"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "physics"
    bl_parent_id = "PHYSICS_PT_fluid"
    bl_options = {'DEFAULT_CLOSED'}

    @classmethod
    def poll(cls, context):
        return domain.fluid_domain(context.object) is not None

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        s = context.object.loopfield_loop
        try:
            layout.label(text="Cache: " + domain.find_cache(domain.fluid_domain(context.object)).describe())
        except CacheError as e:
            layout.label(text=str(e), icon='ERROR')
        col = layout.column()
        col.prop(s, "loop")
        col.prop(s, "auto_start")
        row = col.row()
        row.enabled = not s.auto_start
        row.prop(s, "start")
        col.prop(s, "blocks")
        col.prop(s, "flowline")
        if s.flowline == 'CURVE':
            col.prop(s, "curve")
        col.prop(s, "tolerance")
        col.prop(s, "output_dir")
        row = col.row(heading="Loop Grids")
        row.prop(s, "density", toggle=True)
        row.prop(s, "temperature", toggle=True)
        row.prop(s, "flame", toggle=True)
        row = col.row(heading="Engine Files")
        row.prop(s, "unity_vf", toggle=True)
        row.prop(s, "unreal_fga", toggle=True)
        layout.operator("loopfield.plan_loop", icon='INFO')
        for line in s.plan_text.splitlines():
            layout.label(text=line, icon='ERROR' if line.startswith("Warning") else 'NONE')
        layout.operator("loopfield.bake_loop", icon='RENDER_ANIMATION')


classes = (LOOPFIELD_PT_loop,)
