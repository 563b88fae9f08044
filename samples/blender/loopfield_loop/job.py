"""One loop bake, off Blender's main thread: loopfield.bake over the domain's cache, writing the
engine asset and the looped OpenVDB sequence. No bpy here: the operator copies what the bake needs
out of the scene first, and imports the result into the scene after."""
import os
import threading
import time


def import_loopfield():
    """The loopfield module, or ImportError saying how to get it."""
    try:
        import numpy  # noqa: F401  (loopfield's module needs it; a failed first import cannot be retried)
    except ImportError:
        raise ImportError("Blender's Python has no NumPy, which the loopfield module needs: Blender's own builds "
                          "bundle it; a Linux distribution's Blender uses the system's Python (Debian: "
                          "apt-get install python3-numpy)") from None
    try:
        import loopfield
    except ImportError as e:
        cause = "%s: %s" % (e, e.__cause__) if e.__cause__ else str(e)
        raise ImportError("the loopfield Python module is not installed for Blender's Python (%s): install it "
                          "(pip install loopfield) or set its folder in the add-on's preferences" % cause) from None
    return loopfield


class Request:
    """What one bake reads and writes: plain values taken from the domain and its Loop settings."""

    def __init__(self, cache, out_dir, name, loop, start, blocks, flowline, tolerance, channels, fps,
                 time_scale, engine_formats=()):
        self.cache = cache            # cache.Cache
        self.out_dir = out_dir        # absolute folder
        self.name = name              # file stem: NAME.lfld, NAME_vdb/loop.0000.vdb ...
        self.loop = loop              # K
        self.start = start            # an index into the cache's frames, or "auto"
        self.blocks = blocks
        self.flowline = flowline      # "auto" or a list of (x, y, z) in the cache's coordinates
        self.tolerance = tolerance    # of the top speed, 0.01 for 1 %
        self.channels = list(channels)
        self.fps = fps
        self.time_scale = time_scale  # the domain's Time Scale: Mantaflow's velocity unit needs it
        self.engine_formats = list(engine_formats)  # "vf", "fga": written to NAME_vf/, NAME_fga/

    @property
    def asset_path(self):
        return os.path.join(self.out_dir, self.name + ".lfld")

    @property
    def vdb_dir(self):
        return os.path.join(self.out_dir, self.name + "_vdb")

    def engine_dir(self, format):
        return os.path.join(self.out_dir, self.name + "_" + format)

    def keywords(self):
        """The arguments of loopfield.bake and loopfield.plan for this request."""
        k = dict(loop=self.loop, start=self.start, blocks=self.blocks, flowline=self.flowline, fps=self.fps,
                 mantaflow_time_scale=self.time_scale, tolerance=self.tolerance, channels=self.channels)
        if self.flowline == "auto":
            k["block_size"] = 0  # sized to cover the flow
        return k


def plan(request):
    """loopfield.plan's dict for the request, and the seconds one cache frame took to read, timed
    between the plan's own reads of frames for the coverage (for the estimate)."""
    loopfield = import_loopfield()
    stamps = []
    result = loopfield.plan(request.cache.data_dir, **request.keywords(), vdb_out=request.vdb_dir,
                            progress=lambda done, total: stamps.append(time.monotonic()))
    per_frame = (stamps[-1] - stamps[0]) / (len(stamps) - 1) if len(stamps) > 1 else 0.0
    return result, per_frame


def estimated_seconds(plan_result, per_frame, channels):
    """The bake's reading of the cache: the time a frame took to read while planning, times the frames
    the bake loads, each once more for every channel (its grid is read from the same file)."""
    return per_frame * plan_result["memory"]["input_loads"] * (1 + len(channels))


# Unreal reads at most this many voxels an axis of an .fga vector field.
FGA_MAX_AXIS = 128


def engine_size(format, dims):
    """The voxels an engine file holds: the field's own, or for .fga scaled down to fit Unreal's limit."""
    largest = max(dims)
    if format != "fga" or largest <= FGA_MAX_AXIS:
        return None
    return tuple(max(1, round(d * FGA_MAX_AXIS / largest)) for d in dims)


class BakeJob:
    """Runs the bake on a thread of its own (start()) or on the caller's (run()). Progress is read
    from `done` and `total`; cancel() stops the bake at its next frame and nothing is written."""

    def __init__(self, request, cancel_after=0):
        self.request = request
        self.cancel_after = cancel_after  # > 0: stop after this many frames, as Esc would
        self.done = 0
        self.total = request.loop
        self.error = None                 # a message, when the bake failed
        self.cancelled = False
        self.field = None
        self.seconds = 0.0                # the bake's, writing included
        self._cancel = threading.Event()
        self._thread = None

    def start(self):
        self._thread = threading.Thread(target=self.run, name="loopfield bake", daemon=True)
        self._thread.start()

    def running(self):
        return self._thread is not None and self._thread.is_alive()

    def cancel(self):
        self._cancel.set()

    def join(self):
        if self._thread is not None:
            self._thread.join()

    def _progress(self, done, total):
        self.done, self.total = done, total
        return self._cancel.is_set() or (self.cancel_after > 0 and done >= self.cancel_after)

    def run(self):
        began = time.monotonic()
        try:
            loopfield = import_loopfield()
            r = self.request
            # The VDB sequence appears (its folder made) only once the whole loop is; the asset after it.
            field = loopfield.bake(r.cache.data_dir, **r.keywords(), vdb_out=r.vdb_dir, progress=self._progress)
            field.save(r.asset_path)
            for format in r.engine_formats:
                field.export_frames(format, r.engine_dir(format), name=r.name, resample=engine_size(format, field.dims))
            self.field = field
        except Exception as e:  # reported by the operator: Cancelled, loopfield.Error, OSError, ImportError
            if type(e).__name__ == "Cancelled":
                self.cancelled = True
            else:
                self.error = str(e)
        self.seconds = time.monotonic() - began
