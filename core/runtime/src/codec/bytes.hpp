// Little-endian byte writing and bounds-checked reading for unit payloads and the asset.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "loopfield/error.hpp"

namespace loopfield::detail {

class ByteWriter {
public:
    explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}
    void bytes(const void* p, std::size_t n) {
        const auto* b = static_cast<const std::uint8_t*>(p);
        out_.insert(out_.end(), b, b + n);
    }
    template <class T>
    void pod(const T& v) {
        bytes(&v, sizeof(T));
    }
    void varint(std::uint64_t v) {
        while (v >= 0x80) {
            out_.push_back(std::uint8_t(v | 0x80));
            v >>= 7;
        }
        out_.push_back(std::uint8_t(v));
    }
    std::size_t size() const { return out_.size(); }

private:
    std::vector<std::uint8_t>& out_;
};

/// Reads a payload whose checksum passed but whose content is still untrusted:
/// every read is bounds-checked and throws Error naming `what`.
class ByteReader {
public:
    ByteReader(const std::uint8_t* p, std::size_t n, const char* what) : p_(p), end_(p + n), what_(what) {}
    void bytes(void* dst, std::size_t n) {
        need(n);
        std::memcpy(dst, p_, n);
        p_ += n;
    }
    template <class T>
    T pod() {
        T v;
        bytes(&v, sizeof(T));
        return v;
    }
    std::uint64_t varint() {
        std::uint64_t v = 0;
        for (int shift = 0; shift < 64; shift += 7) {
            need(1);
            const std::uint8_t b = *p_++;
            v |= std::uint64_t(b & 0x7f) << shift;
            if (!(b & 0x80)) return v;
        }
        fail("varint longer than 10 bytes");
    }
    const std::uint8_t* take(std::size_t n) {
        need(n);
        const std::uint8_t* p = p_;
        p_ += n;
        return p;
    }
    std::size_t remaining() const { return std::size_t(end_ - p_); }
    [[noreturn]] void fail(const std::string& problem) const { throw Error(std::string(what_) + ": " + problem); }

private:
    void need(std::size_t n) const {
        if (std::size_t(end_ - p_) < n) fail("payload ends early (corrupt unit)");
    }
    const std::uint8_t* p_;
    const std::uint8_t* end_;
    const char* what_;
};

inline std::uint64_t zigzag(std::int64_t v) { return (std::uint64_t(v) << 1) ^ std::uint64_t(v >> 63); }
inline std::int64_t unzigzag(std::uint64_t v) { return std::int64_t(v >> 1) ^ -std::int64_t(v & 1); }

}  // namespace loopfield::detail
