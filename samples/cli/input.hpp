// loopfield CLI — the options that describe an input, for io::open_input().
#pragma once

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "loopfield/grid.hpp"
#include "loopfield/io/input.hpp"

namespace loopfield::cli {

struct InputOptions {
    std::string path;
    io::InputOptions read;
    const CLI::Option* fps_option = nullptr;  // tells a given --fps from the default (VDB files may carry one)
};

/// Adds INPUT and the options that describe it (--input-format, --voxel-size, --origin, --fps,
/// --tiles-x, --slices, and the VDB ones when VDB caches are built). The path is the required
/// positional `path_name`, or with an option name ("--input") that optional option.
void add_input_options(CLI::App& command, InputOptions& options, const std::string& path_name = "INPUT",
                       const std::string& path_help = "Input frames");

/// Reads the whole input sequence (what the reader chose goes to stderr); throws Error naming the
/// file and problem.
Sequence load_input(const InputOptions& options);

/// The same input as a FrameSource for the bake, reading frames on demand (and, for a VDB cache,
/// its scalar grids as channels: io::open_channels).
io::OpenedInput open_input(const InputOptions& options);

}  // namespace loopfield::cli
