"""Plan Loop and Bake Loop, on the active fluid domain."""
import bpy

from . import domain, job, volume
from .cache import CacheError
from .settings import add_module_path


def bake_error(request, error):
    """A loopfield error about the cache, with what to do when the cache is too short for the loop."""
    text = "%s: %s" % (request.cache.describe(), error)
    return text + ("; bake more frames of the fluid, or make K shorter" if "needs at least" in text else "")


def megabytes(n):
    return "%.0f MB" % (n / 1e6) if n >= 1e6 else "%.1f MB" % (n / 1e6)


def plan_lines(result, per_frame, channels):
    """The plan as the panel shows it: frames read, energy covered, memory, time; the warnings."""
    p, c, m = result["plan"], result["coverage"], result["memory"]
    lines = ["Loop of K = %d from cache frame index %d, %d blocks" % (p["loop"], p["start"], p["block_count"]),
             "Reads frames %d-%d of %d" % (p["frames_read"]["first"], p["frames_read"]["last"], p["frames_available"]),
             "Blocks cover %.0f %% of the kinetic energy" % (100.0 * c["energy_covered"]),
             "Memory %s" % megabytes(m["total_bytes"]),
             "Time: reading the cache about %.0f s, then blending, encoding and writing"
             % job.estimated_seconds(result, per_frame, channels)]
    return lines + ["Warning: " + w for w in result["warnings"]]


# Domains (by object name) with a bake running in the background: one bake at a time for each,
# since two would write the same files.
baking = set()
# How each domain's last Bake Loop ended, as reported ({'INFO'}, {'WARNING'} or {'ERROR'}, and the
# message): for scripts, since a modal operator's report reaches only the status bar and Info log.
outcomes = {}


class LoopOperator:
    @classmethod
    def poll(cls, context):
        obj = context.object
        return domain.fluid_domain(obj) is not None and obj.name not in baking

    def request(self, context):
        add_module_path(context)
        return domain.request(context, context.object)


class LOOPFIELD_OT_plan_loop(LoopOperator, bpy.types.Operator):
    bl_idname = "loopfield.plan_loop"
    bl_label = "Plan Loop"
    bl_description = "What Bake Loop would do: the frames it reads, what its blocks cover, its memory and time"

    def execute(self, context):
        try:
            r = self.request(context)
        except (CacheError, ImportError, OSError) as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        try:
            result, per_frame = job.plan(r)
        except Exception as e:  # loopfield.Error: a loop too long for the cache, a bad option
            self.report({'ERROR'}, bake_error(r, e))
            return {'CANCELLED'}
        lines = plan_lines(result, per_frame, r.channels)
        context.object.loopfield_loop.plan_text = "\n".join(lines)
        self.report({'INFO'}, "; ".join(lines))
        return {'FINISHED'}


class LOOPFIELD_OT_bake_loop(LoopOperator, bpy.types.Operator):
    bl_idname = "loopfield.bake_loop"
    bl_label = "Bake Loop"
    bl_description = ("Bake a seamless loop of the domain's cache: the engine asset (.lfld) and a looped OpenVDB "
                      "sequence imported as a Volume that repeats. Esc cancels; nothing is written then")

    cancel_after: bpy.props.IntProperty(
        default=0, min=0, options={'HIDDEN', 'SKIP_SAVE'},
        description="Stop after this many frames, as Esc does (for scripts)")

    def begin(self, context):
        self._domain_name = context.object.name  # not the object: undo may replace it while the bake runs
        try:
            self._request = self.request(context)
            job.import_loopfield()
        except (CacheError, ImportError, OSError) as e:
            self.tell({'ERROR'}, str(e))
            return False
        self._job = job.BakeJob(self._request, self.cancel_after)
        return True

    def tell(self, level, message):
        """report(), and the outcome kept for scripts (bpy resolves self.report to Blender's own first)."""
        outcomes[self._domain_name] = (sorted(level)[0], message)
        self.report(level, message)

    def finish(self, context):
        """Reports how the job ended; on success, puts the loop in the scene."""
        j, r = self._job, self._request
        if j.cancelled:
            self.tell({'WARNING'}, "Bake Loop cancelled after %d of %d frames; nothing was written" % (j.done, j.total))
            return {'CANCELLED'}
        if j.error:
            self.tell({'ERROR'}, bake_error(r, j.error))
            return {'CANCELLED'}
        dom = bpy.data.objects.get(self._domain_name)
        ds = domain.fluid_domain(dom)
        if ds is None:
            self.tell({'WARNING'}, "Baked %s and %s; the domain %s is gone, so no Volume was added"
                        % (r.asset_path, r.vdb_dir, self._domain_name))
            return {'FINISHED'}
        obj = volume.import_loop(context, dom, r.vdb_dir, r.loop, domain.cache_offset(dom, ds))
        also = "".join(", " + r.engine_dir(f) for f in r.engine_formats)
        self.tell({'INFO'}, "Baked a loop of %d frames in %.0f s: %s (%.1fx smaller than float32) and %s%s, shown as %s"
                    % (r.loop, j.seconds, r.asset_path, j.field.compression_ratio, r.vdb_dir, also, obj.name))
        return {'FINISHED'}

    def execute(self, context):  # the whole bake at once: background mode and scripts
        if not self.begin(context):
            return {'CANCELLED'}
        self._job.run()
        return self.finish(context)

    def invoke(self, context, _event):
        if context.window is None:
            return self.execute(context)
        if not self.begin(context):
            return {'CANCELLED'}
        self._job.start()
        baking.add(self._domain_name)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.2, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, self._request.loop)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        j = self._job
        if event.type == 'ESC':
            j.cancel()
        if event.type in {'TIMER', 'ESC'}:
            if j.running():
                context.window_manager.progress_update(j.done)
                context.workspace.status_text_set("loopfield: baking the loop, frame %d of %d (Esc to cancel)"
                                                  % (j.done, j.total))
                return {'RUNNING_MODAL'}
            self.end_modal(context)
            return self.finish(context)
        return {'PASS_THROUGH'}

    def cancel(self, context):  # Blender drops the handler: a file loaded, the window closed
        self._job.cancel()
        self.end_modal(context)

    def end_modal(self, context):
        self._job.join()
        baking.discard(self._domain_name)
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        if context.workspace:
            context.workspace.status_text_set(None)


classes = (LOOPFIELD_OT_plan_loop, LOOPFIELD_OT_bake_loop)
