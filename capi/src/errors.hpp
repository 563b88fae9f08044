// loopfield C ABI — results, the thread-local message, and the one try/catch of every entry point.
#pragma once

#include <algorithm>
#include <array>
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

/// The sizes an options struct has shipped with before this header's, oldest first.
template <std::size_t N>
using OlderSizes = std::array<std::uint32_t, N>;

/// Options structs: the caller's struct over the defaults. Only sizes this library has
/// shipped are accepted: sizeof(T) and the `older` sizes of earlier releases, whose callers
/// get the defaults in every field past their size. The result's size is sizeof(T).
template <class T, std::size_t N = 0>
T read_struct(const T* in, const T& defaults, const char* what, const OlderSizes<N>& older = {}) {
    if (!in) return defaults;
    if (in->size != sizeof(T) && std::find(older.begin(), older.end(), in->size) == older.end())
        throw Failure(LF_ERROR_STRUCT_SIZE, std::string(what) + ".size is " + std::to_string(in->size) + ", expected " +
                                                std::to_string(sizeof(T)) + " (fill it with its _default() call)");
    T out = defaults;
    std::memcpy(&out, in, in->size);
    out.size = sizeof(T);
    return out;
}

/// lf_*_options_default: a caller that set `size` to one of the `older` sizes (built against an
/// earlier header) gets that many bytes and keeps its size; any other caller the whole struct.
template <class T, std::size_t N = 0>
void write_defaults(T* out, const T& defaults, const OlderSizes<N>& older = {}) {
    require(out, "options");
    const bool older_caller = std::find(older.begin(), older.end(), out->size) != older.end();
    const std::uint32_t size = older_caller ? out->size : std::uint32_t(sizeof(T));
    T value = defaults;
    value.size = size;
    std::memcpy(out, &value, size);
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
