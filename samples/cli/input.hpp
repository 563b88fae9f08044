// loopfield CLI — reading an input sequence in any format the io area supports.
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "loopfield/grid.hpp"

namespace loopfield::cli {

struct InputOptions {
    std::string path;
    std::string format;  // empty: by extension
    Grid placement;      // origin and voxel size for formats that carry none
    double fps = 24.0;
    int tiles_x = 0;     // plain EXR atlas: tiles per row
    int slices = 0;      // plain EXR atlas: slice count (nz)
#ifdef LOOPFIELD_HAVE_OPENVDB  // OpenVDB caches (io/vdb)
    std::string vdb_grid;             // --grid: velocity grid (default: first of vel, velocity, v)
    bool vdb_fill_gaps = false;       // --fill-gaps: interpolate missing frame numbers
    std::string vdb_domain = "auto";  // --domain: auto, active, resolution or i0,j0,k0,i1,j1,k1
    const CLI::Option* fps_option = nullptr;  // tells a given --fps from the default (VDB files may carry one)
#endif
};

/// The formats load_input reads, for messages: "npy, exr, vf, fga".
std::string input_formats();

/// Adds INPUT and the options that describe it (--input-format, --voxel-size,
/// --origin, --fps, --tiles-x, --slices).
void add_input_options(CLI::App& command, InputOptions& options);

/// The format of an input: --input-format, else the extension (of the file,
/// or of the pattern), else for a directory the one known extension in it.
std::string input_format(const InputOptions& options);

/// Reads the whole input sequence; throws Error naming the file and problem.
/// EXR, .vf and .fga inputs are one file, a frame pattern (frame.%04d.exr,
/// frame.####.exr) or a directory of numbered files.
Sequence load_input(const InputOptions& options);

/// The same input as a FrameSource for the bake: EXR, .vf and .fga frames are
/// read from their files on demand (memory bounded by the frames in use, every
/// header checked up front for EXR); other formats are read whole.
std::unique_ptr<FrameSource> open_input(const InputOptions& options);

}  // namespace loopfield::cli
