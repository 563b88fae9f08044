// loopfield — write a file so that a crash never leaves a half file under its name.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace loopfield {

/// Calls `write` with a stream on a temporary file in the same directory as
/// `path`, flushes it to disk (fsync), and renames it to `path`. On any failure
/// (an exception from `write`, a write error, a failed rename) the temporary file
/// is removed, `path` is left as it was, and Error is thrown naming the file.
void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// The same for writers that need a file name (libraries that open the file
/// themselves): `write` gets the temporary file's path and must create it there.
void write_file_atomically_to_path(const std::string& path, const std::function<void(const std::string& temp)>& write);

}  // namespace loopfield
