// loopfield C ABI / Python — opening an .lfld file, telling a file that cannot be opened from a bad asset.
#pragma once

#include <memory>
#include <string>

#include "loopfield/error.hpp"
#include "loopfield/field.hpp"

namespace loopfield::bridge {

/// A file the system would not open (missing, unreadable), with its errno: the C ABI's
/// LF_ERROR_IO, Python's OSError.
class FileError : public Error {
public:
    FileError(const std::string& message, int error_number) : Error(message), error_number_(error_number) {}
    int error_number() const { return error_number_; }

private:
    int error_number_;
};

/// Field::open(path). Field::open reports every failure as Error; when it fails and the file
/// cannot be opened for reading, throws FileError (Field::open's message and the errno) instead.
/// The file is probed only after a failure, to classify it, never to decide whether to open it.
std::shared_ptr<const Field> open_field_file(const std::string& path);

}  // namespace loopfield::bridge
