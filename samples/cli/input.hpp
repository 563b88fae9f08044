// loopfield CLI — reading an input sequence in any format the io area supports.
#pragma once

#include <string>

#include <CLI/CLI.hpp>

#include "loopfield/grid.hpp"

namespace loopfield::cli {

struct InputOptions {
    std::string path;
    std::string format;  // empty: by extension
    Grid placement;      // origin and voxel size for formats that carry none
    double fps = 24.0;
};

/// Adds INPUT and the options that describe it (--input-format, --voxel-size, --origin, --fps).
void add_input_options(CLI::App& command, InputOptions& options);

/// Reads the whole input sequence; throws Error naming the file and problem.
Sequence load_input(const InputOptions& options);

}  // namespace loopfield::cli
