"""The looped OpenVDB sequence in the scene: a Volume object that repeats it forever."""
import os

import bpy


def fire_material(name):
    """Smoke and fire from the looped grids: a Principled Volume reading density and temperature,
    with the flame's blackbody glow."""
    material = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    material.use_nodes = True
    nodes = material.node_tree.nodes
    nodes.clear()
    shader = nodes.new("ShaderNodeVolumePrincipled")
    shader.inputs["Density"].default_value = 5.0
    shader.inputs["Density Attribute"].default_value = "density"
    shader.inputs["Temperature Attribute"].default_value = "temperature"
    shader.inputs["Blackbody Intensity"].default_value = 1.0
    out = nodes.new("ShaderNodeOutputMaterial")
    material.node_tree.links.new(shader.outputs["Volume"], out.inputs["Volume"])
    return material


def import_loop(context, domain_obj, vdb_dir, loop, offset):
    """A Volume object (made, or updated on a bake again) playing the K files of `vdb_dir` from the
    scene's first frame, repeating forever, placed where the domain's cache is, with the domain's
    material (a fire material when the domain has none)."""
    files = sorted(f for f in os.listdir(vdb_dir) if f.startswith("loop.") and f.endswith(".vdb"))
    name = domain_obj.name + " Loop"
    volume = bpy.data.volumes.get(name) or bpy.data.volumes.new(name)
    volume.filepath = os.path.join(vdb_dir, files[0])
    volume.is_sequence = True
    volume.frame_duration = loop
    volume.frame_start = context.scene.frame_start
    volume.frame_offset = -1  # Blender counts a sequence's files from 1; the loop's start at 0
    volume.sequence_mode = 'REPEAT'
    obj = bpy.data.objects.get(name)
    if obj is None:
        obj = bpy.data.objects.new(name, volume)
    obj.data = volume
    if context.scene.objects.get(name) is None:
        context.scene.collection.objects.link(obj)
    obj.location = offset
    material = domain_obj.active_material or fire_material(name)
    volume.materials.clear()
    volume.materials.append(material)
    return obj
