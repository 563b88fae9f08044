// loopfield — one way in for every front end (the tool, the C ABI, Python): a path and its options
// to a FrameSource, whatever the format.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "loopfield/channels.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::io {

struct InputOptions {
    std::string format;       // "npy", "exr", "vf", "fga", "vdb", ...; empty: from the path (see input_format)
    Grid placement;           // origin and voxel size for formats that carry none (.npy, .vf, plain EXR)
    double fps = 24.0;        // the frame rate, for formats that carry none
    bool fps_given = false;   // the user stated fps: it overrides a rate the files carry (VDB)
    int exr_tiles_x = 0;      // plain EXR atlases (no loopfield attributes): tiles per row
    int exr_slices = 0;       // ... and the slice count nz
    std::string vdb_grid;             // VDB: the velocity grid (empty: the first of vel, velocity, v)
    bool vdb_fill_gaps = false;       // VDB: interpolate missing frame numbers
    std::string vdb_domain = "auto";  // VDB: auto, active, resolution or i0,j0,k0,i1,j1,k1
    std::string vdb_velocity_unit = "auto";  // VDB: auto, world or mantaflow (io::VdbVelocityUnit)
    double vdb_mantaflow_time_scale = 1.0;   // VDB: the Blender domain's Time Scale, for Mantaflow units
};

/// An opened input: its frames, and lines saying what the reader chose (VDB: the domain, filled gaps).
struct OpenedInput {
    std::unique_ptr<FrameSource> source;
    std::string report;
    /// The input's scalar grid `name` (density, temperature, flame) as a channel frame for frame with
    /// `source` (loopfield/channels.hpp); empty for formats that carry none (of the built-in ones, only
    /// VDB caches do). Call it while `source` lives.
    std::function<std::unique_ptr<ScalarSource>(const std::string& name)> open_channel;
};

/// The named scalar channels of an opened input, in the order named. Throws Error naming `path` when
/// its format carries no scalar grids, and when a name is empty or repeated; the reader names a grid
/// the files lack.
std::vector<std::unique_ptr<ScalarSource>> open_channels(const OpenedInput& input, const std::string& path,
                                                         const std::vector<std::string>& names);

/// Opens one format. The built-in ones are npy, exr, vf, fga and lfld (a baked loop, its frames
/// decoded when asked for); loopfield::vdb adds vdb
/// (io::add_vdb_input() in loopfield/io/vdb.hpp), and an application may add its own.
using InputOpener = std::function<OpenedInput(const std::string& path, const InputOptions& options)>;
/// Adds (or replaces) the opener of `format` (lower case, as extensions are matched). Thread-safe.
void add_input_format(const std::string& format, InputOpener opener);

/// The formats open_input() reads, in the order added: "npy, exr, vf, fga, lfld[, vdb]".
std::vector<std::string> input_formats();
std::string input_formats_text();

/// The format of an input: options.format (lower-cased), else the extension of the file (or of the
/// pattern, frame.%04d.exr), else for a directory the one known extension of the files in it.
/// Throws Error naming the path when a directory holds none or several.
std::string input_format(const std::string& path, const InputOptions& options);

/// The input as a FrameSource that reads frames when the bake asks for them, so memory stays bounded
/// by the frames in use, for every format. Throws Error naming the path: an unknown format lists the
/// known ones.
OpenedInput open_input(const std::string& path, const InputOptions& options);

/// The whole input in memory.
Sequence load_input(const std::string& path, const InputOptions& options, std::string* report = nullptr);

}  // namespace loopfield::io
