// loopfield — the one exception type the library throws.
#pragma once

#include <stdexcept>
#include <string>

namespace loopfield {

/// What kind of failure an Error is, set where it is raised; front ends map it (the C ABI to an
/// lf_result, Python to an exception type) instead of guessing from the call that failed.
enum class ErrorKind {
    invalid,           ///< a value, file content or option the library refused (the message says which)
    file,              ///< the system would not open, read, map or write a file (FileError)
    buffer_too_small,  ///< a caller's array holds fewer values than the call needs
    cancelled,         ///< the caller asked a long operation to stop
};

/// Thrown by every public entry point on invalid input or a failed operation.
/// The message names the problem: which file, which field, which value.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message, ErrorKind kind = ErrorKind::invalid)
        : std::runtime_error(message), kind_(kind) {}
    ErrorKind kind() const { return kind_; }

private:
    ErrorKind kind_;
};

/// A file the system would not open, read, map or write (missing, unreadable, a directory, a full
/// disk), as opposed to bytes the library refused: the C ABI's LF_ERROR_IO, Python's OSError.
/// Carries the errno.
class FileError : public Error {
public:
    FileError(const std::string& message, int error_number) : Error(message, ErrorKind::file), error_number_(error_number) {}
    int error_number() const { return error_number_; }

private:
    int error_number_;
};

/// A caller's array that holds fewer values than the call needs (the C ABI's LF_ERROR_BUFFER_TOO_SMALL).
class BufferTooSmall : public Error {
public:
    explicit BufferTooSmall(const std::string& message) : Error(message, ErrorKind::buffer_too_small) {}
};

/// A long operation stopped because its caller asked it to (a bake's cancel flag).
class Cancelled : public Error {
public:
    explicit Cancelled(const std::string& message = "cancelled") : Error(message, ErrorKind::cancelled) {}
};

}  // namespace loopfield
