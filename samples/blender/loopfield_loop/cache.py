"""A fluid domain's cache as the bake reads it: checked before anything is baked.

Plain Python over the file system (no bpy), so the panel, the operators and the tests share
one reading of what is there and one wording of what is wrong.
"""
import os
import re

# Mantaflow's data files: fluid_data_0001.vdb, one per frame.
FRAME_FILE = re.compile(r"^fluid_data_(\d+)\.vdb$")
# What the loop can carry beside the velocity, in the order offered.
CHANNELS = ("density", "temperature", "flame")


class CacheError(Exception):
    """A cache the bake cannot read; the message says what to do."""


class Cache:
    """The data folder of a baked Gas domain: its frame numbers, all present."""

    def __init__(self, data_dir, numbers):
        self.data_dir = data_dir
        self.numbers = numbers

    @property
    def first(self):
        return self.numbers[0]

    @property
    def last(self):
        return self.numbers[-1]

    @property
    def frame_count(self):
        return len(self.numbers)

    def path(self, number):
        return os.path.join(self.data_dir, "fluid_data_%04d.vdb" % number)

    def describe(self):
        return "%d frames (%d-%d) in %s" % (self.frame_count, self.first, self.last, self.data_dir)


def missing_text(missing):
    shown = ", ".join(str(n) for n in missing[:8])
    return shown + (" and %d more" % (len(missing) - 8) if len(missing) > 8 else "")


def find_cache(cache_directory, data_format):
    """The cache of a domain whose settings are `cache_directory` (absolute) and `data_format`
    (cache_data_format). Raises CacheError: not OpenVDB, nothing baked, or a gap in the frames."""
    data_dir = os.path.join(cache_directory, "data")
    if data_format != "OPENVDB":
        raise CacheError("the domain's cache is in the %s format; loopfield reads OpenVDB: set Cache > Format "
                         "Volumes to OpenVDB and bake the fluid again" % data_format)
    names = os.listdir(data_dir) if os.path.isdir(data_dir) else []
    numbers = sorted(int(m.group(1)) for m in map(FRAME_FILE.match, names) if m)
    if not numbers:
        raise CacheError("the domain has no baked cache in %s: bake the fluid first (Physics > Fluid > Cache > "
                         "Bake Data)" % data_dir)
    present = set(numbers)
    missing = [n for n in range(numbers[0], numbers[-1] + 1) if n not in present]
    if missing:
        raise CacheError("the cache in %s has a gap: frame%s %s missing between %d and %d; bake the fluid again so "
                         "that every frame is there" % (data_dir, "s" if len(missing) > 1 else "",
                                                         missing_text(missing), numbers[0], numbers[-1]))
    return Cache(data_dir, numbers)


def start_index(cache, start_frame):
    """The cache frame `start_frame` (a scene frame number) as an index into the cache's frames."""
    if not cache.first <= start_frame <= cache.last:
        raise CacheError("the loop's start frame %d is outside the cache's frames %d-%d"
                         % (start_frame, cache.first, cache.last))
    return start_frame - cache.first
