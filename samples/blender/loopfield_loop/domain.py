"""What the bake needs from a fluid domain and its Loop settings, and where its cache sits in the world."""
import os

import bpy
from mathutils import Vector

from . import cache as cache_files
from .job import Request


def fluid_domain(obj):
    """The Gas domain settings of `obj`, or None."""
    for m in obj.modifiers if obj else ():
        if m.type == 'FLUID' and m.fluid_type == 'DOMAIN' and m.domain_settings.domain_type == 'GAS':
            return m.domain_settings
    return None


def find_cache(domain_settings):
    """cache.find_cache on the domain's own cache folder (a relative path taken from the .blend)."""
    return cache_files.find_cache(bpy.path.abspath(domain_settings.cache_directory), domain_settings.cache_data_format)


def voxel_size(obj, domain_settings):
    """Mantaflow's cell: the domain's longest side over its resolution divisions."""
    return max(obj.dimensions) / domain_settings.resolution_max


def cache_offset(obj, domain_settings):
    """World position of the cache's coordinate origin. Mantaflow's VDB files put cell i's centre at
    i x voxel size; in the scene it sits at the domain's lowest corner plus (i + 1/2) x voxel size."""
    corners = [obj.matrix_world @ Vector(c) for c in obj.bound_box]
    lowest = Vector((min(c.x for c in corners), min(c.y for c in corners), min(c.z for c in corners)))
    return lowest + Vector((0.5, 0.5, 0.5)) * voxel_size(obj, domain_settings)


def curve_points(curve):
    """A curve object's points in world space, spline by spline, in order."""
    points = []
    for spline in curve.data.splines:
        items = spline.bezier_points if spline.type == 'BEZIER' else spline.points
        points += [curve.matrix_world @ Vector(p.co[:3]) for p in items]
    return points


def request(context, obj):
    """The bake Request for domain object `obj`; raises CacheError naming what is wrong."""
    ds = fluid_domain(obj)
    if ds is None:
        raise cache_files.CacheError("%s is not a Gas fluid domain" % obj.name)
    s = obj.loopfield_loop
    cache = find_cache(ds)
    if s.flowline == 'CURVE':
        if s.curve is None:
            raise cache_files.CacheError("the flow line is set to Curve, but no curve object is chosen")
        offset = cache_offset(obj, ds)
        flowline = [tuple(p - offset) for p in curve_points(s.curve)]
        if len(flowline) < 2:
            raise cache_files.CacheError("the curve %s has %d point; a flow line needs 2 or more"
                                         % (s.curve.name, len(flowline)))
    else:
        flowline = "auto"
    render = context.scene.render
    out_dir = bpy.path.abspath(s.output_dir)
    if not out_dir:
        raise cache_files.CacheError("no output folder is set")
    if not os.path.isabs(out_dir):  # "//loop/" in a file never saved: Blender's working directory
        raise cache_files.CacheError("the output folder %s is relative to the .blend file, which is not saved yet: "
                                     "save it, or choose an absolute folder" % s.output_dir)
    return Request(cache=cache, out_dir=os.path.normpath(out_dir), name=bpy.path.clean_name(obj.name),
                   loop=s.loop, start="auto" if s.auto_start else cache_files.start_index(cache, s.start),
                   blocks=s.blocks, flowline=flowline, tolerance=s.tolerance, channels=s.channels(),
                   fps=render.fps / render.fps_base, time_scale=ds.time_scale,
                   engine_formats=[f for f, on in (("vf", s.unity_vf), ("fga", s.unreal_fga)) if on])
