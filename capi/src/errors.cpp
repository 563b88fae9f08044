#include "errors.hpp"

#include <new>

#include "loopfield/error.hpp"

namespace loopfield::capi {
namespace {

thread_local std::string last_error;

// The one table from a library error's kind to a result; `invalid` is what the entry point
// says an invalid value means there (an asset for lf_sample, input for lf_bake, ...).
lf_result result_of(ErrorKind kind, lf_result invalid) {
    switch (kind) {
        case ErrorKind::invalid: return invalid;
        case ErrorKind::file: return LF_ERROR_IO;
        case ErrorKind::buffer_too_small: return LF_ERROR_BUFFER_TOO_SMALL;
        case ErrorKind::cancelled: return LF_ERROR_CANCELLED;
    }
    return LF_ERROR_INTERNAL;
}

}  // namespace

void clear_error() { last_error.clear(); }

lf_result fail_from_exception(const char* function, lf_result error_code) noexcept {
    lf_result code = LF_ERROR_INTERNAL;
    const char* message = "unknown exception";
    try {
        throw;
    } catch (const Failure& e) {
        code = e.code();
        message = e.what();
    } catch (const Error& e) {
        code = result_of(e.kind(), error_code);
        message = e.what();
    } catch (const std::bad_alloc&) {
        code = LF_ERROR_OUT_OF_MEMORY;
        message = "out of memory";
    } catch (const std::exception& e) {
        message = e.what();
    } catch (...) {
    }
    try {
        last_error = std::string(function) + ": " + message;
    } catch (...) {
        last_error.clear();  // out of memory for the message itself: the result still says what happened
    }
    return code;
}

void check_header_version(std::uint32_t header_version) {
    const std::uint32_t major = LF_VERSION_GET_MAJOR(header_version), minor = LF_VERSION_GET_MINOR(header_version);
    if (major != LF_VERSION_MAJOR || minor > LF_VERSION_MINOR)
        throw Failure(LF_ERROR_VERSION_MISMATCH,
                      "header version " + std::to_string(major) + "." + std::to_string(minor) + "." +
                          std::to_string(LF_VERSION_GET_PATCH(header_version)) + " does not match library " +
                          std::to_string(LF_VERSION_MAJOR) + "." + std::to_string(LF_VERSION_MINOR) + "." +
                          std::to_string(LF_VERSION_PATCH) + " (same major, minor not newer)");
}

}  // namespace loopfield::capi

extern "C" {

LF_API uint32_t LF_CALL lf_version(void) { return LF_HEADER_VERSION; }

LF_API const char* LF_CALL lf_result_string(int32_t result) {
    switch (result) {
#define LF_NAME(r) \
    case r: return #r;
        LF_NAME(LF_OK)
        LF_NAME(LF_ERROR_NULL_POINTER)
        LF_NAME(LF_ERROR_INVALID_ARGUMENT)
        LF_NAME(LF_ERROR_STRUCT_SIZE)
        LF_NAME(LF_ERROR_VERSION_MISMATCH)
        LF_NAME(LF_ERROR_BUFFER_TOO_SMALL)
        LF_NAME(LF_ERROR_OUT_OF_RANGE)
        LF_NAME(LF_ERROR_IO)
        LF_NAME(LF_ERROR_INVALID_ASSET)
        LF_NAME(LF_ERROR_INVALID_INPUT)
        LF_NAME(LF_ERROR_CANCELLED)
        LF_NAME(LF_ERROR_CALLBACK)
        LF_NAME(LF_ERROR_OUT_OF_MEMORY)
        LF_NAME(LF_ERROR_INTERNAL)
#undef LF_NAME
    }
    return "LF_ERROR_UNKNOWN";
}

LF_API const char* LF_CALL lf_last_error(void) { return loopfield::capi::last_error.c_str(); }

}  // extern "C"
