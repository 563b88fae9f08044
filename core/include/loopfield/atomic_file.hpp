// loopfield — write a file so that a crash never leaves a half file under its name.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace loopfield {

/// Calls `write` with a stream on a temporary file in the same directory as
/// `path`, flushes it, and renames it to `path`. On any failure (an exception
/// from `write`, a write error, a failed rename) the temporary file is removed,
/// `path` is left as it was, and Error is thrown naming the file.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace loopfield
