"""What run_addon.py and run_modal.py both do first inside Blender: install and enable the add-on from
its zip, point it at the loopfield package under test, and set up the Loop of the saved fire's domain."""
import addon_utils
import bpy


def install(config):
    """The domain object, its Loop settings, and its fluid domain settings."""
    bpy.ops.preferences.addon_install(filepath=config["addon_zip"], overwrite=True)
    addon_utils.enable("loopfield_loop", default_set=True, handle_error=None)
    bpy.context.preferences.addons["loopfield_loop"].preferences.module_path = config["module_path"]
    import loopfield_loop.domain  # installed just now

    domain_obj = bpy.data.objects["Fire Domain"]
    bpy.context.view_layer.objects.active = domain_obj
    settings = domain_obj.loopfield_loop
    settings.loop = config["loop"]
    settings.output_dir = config["out_dir"]
    settings.unity_vf = settings.unreal_fga = True
    return domain_obj, settings, loopfield_loop.domain.fluid_domain(domain_obj)
