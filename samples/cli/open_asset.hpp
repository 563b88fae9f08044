// loopfield CLI — the baked loop a command reads (preview, sample, decode).
#pragma once

#include <memory>
#include <string>

#include "loopfield/field.hpp"

namespace loopfield::cli {

/// Opens the .lfld asset at `path` for `command`. A path of another extension is a usage error
/// ("sample: loop.npy is not an .lfld asset"); a file that is no readable asset throws Error.
std::shared_ptr<const Field> open_asset(const std::string& command, const std::string& path);

}  // namespace loopfield::cli
