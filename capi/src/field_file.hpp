// loopfield C ABI / Python — opening an .lfld file.
#pragma once

#include <memory>
#include <string>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"

namespace loopfield::bridge {

/// A file the system would not open (the C ABI's LF_ERROR_IO, Python's OSError).
using FileError = loopfield::FileError;

/// Field::open(path): a file the system refuses is FileError, a bad asset Error.
inline std::shared_ptr<const Field> open_field_file(const std::string& path) { return Field::open(path); }

}  // namespace loopfield::bridge
