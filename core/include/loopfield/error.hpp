// loopfield — the one exception type the library throws.
#pragma once

#include <stdexcept>
#include <string>

namespace loopfield {

/// Thrown by every public entry point on invalid input or a failed operation.
/// The message names the problem: which file, which field, which value.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A file the system would not open, read, map or write (missing, unreadable, a directory, a full
/// disk), as opposed to bytes the library refused: the C ABI's LF_ERROR_IO, Python's OSError.
/// Carries the errno.
class FileError : public Error {
public:
    FileError(const std::string& message, int error_number) : Error(message), error_number_(error_number) {}
    int error_number() const { return error_number_; }

private:
    int error_number_;
};

}  // namespace loopfield
