// loopfield C ABI — results, the thread-local message, and the one try/catch of every entry point.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "loopfield.h"

namespace loopfield::capi {

/// A failure the C layer itself detects, with the result it maps to.
class Failure : public std::runtime_error {
public:
    Failure(lf_result code, const std::string& message) : std::runtime_error(message), code_(code) {}
    lf_result code() const { return code_; }

private:
    lf_result code_;
};

void clear_error();
/// Maps the exception being handled to a result and records "function: message".
/// `error_code` is the result a loopfield::Error means in this entry point.
lf_result fail_from_exception(const char* function, lf_result error_code) noexcept;

/// An enum value from the C side, refused (naming `what`) outside [0, last].
template <class Enum>
inline Enum checked_enum(std::int32_t value, std::int32_t last, const char* what) {
    if (value < 0 || value > last)
        throw Failure(LF_ERROR_INVALID_ARGUMENT,
                      std::string(what) + " is " + std::to_string(value) + ", not in [0, " + std::to_string(last) + "]");
    return Enum(value);
}


/// Throws Failure(LF_ERROR_NULL_POINTER) naming `what` when p is null.
inline void require(const void* p, const char* what) {
    if (!p) throw Failure(LF_ERROR_NULL_POINTER, std::string(what) + " is NULL");
}

/// Refuses a header of another major version, or a newer minor version than this library.
void check_header_version(std::uint32_t header_version);

/// Options structs: the caller's struct over the defaults. Only sizes this library has
/// shipped are accepted (one so far per struct); a field past the caller's size keeps
/// its default, so a struct may grow in a later minor version.
template <class T>
T read_struct(const T* in, const T& defaults, const char* what) {
    if (!in) return defaults;
    if (in->size != sizeof(T))
        throw Failure(LF_ERROR_STRUCT_SIZE, std::string(what) + ".size is " + std::to_string(in->size) + ", expected " +
                                                std::to_string(sizeof(T)) + " (fill it with its _default() call)");
    T out = defaults;
    std::memcpy(&out, in, in->size);
    return out;
}

/// Output structs: the caller sets `size`; the library fills that many bytes.
template <class T>
void write_struct(T* out, T value, const char* what) {
    require(out, what);
    if (out->size != sizeof(T))
        throw Failure(LF_ERROR_STRUCT_SIZE, std::string(what) + "->size is " + std::to_string(out->size) +
                                                ", expected " + std::to_string(sizeof(T)));
    value.size = out->size;
    std::memcpy(out, &value, out->size);
}

}  // namespace loopfield::capi

// Every entry point: LF_ENTRY_BEGIN ... LF_ENTRY_END(result a loopfield::Error maps to).
#define LF_ENTRY_BEGIN \
    try {              \
        ::loopfield::capi::clear_error();
#define LF_ENTRY_END(error_code)                                              \
    return LF_OK;                                                             \
    }                                                                         \
    catch (...) {                                                             \
        return ::loopfield::capi::fail_from_exception(__func__, (error_code)); \
    }
