// `pred`'s zstd access: this thread's decompression contexts, and the block-by-block
// decompression of format 1.0's single-stream units.
#pragma once

#define ZSTD_STATIC_LINKING_ONLY  // magicless frames and the block-by-block API: zstd is linked statically
#include <zstd.h>

#include <cstddef>
#include <cstdint>

#include "bytes.hpp"

namespace loopfield::detail::pred {

struct ZstdDecoder {
    ZSTD_DCtx* d = ZSTD_createDCtx();         // single-stream units (format 1.0)
    ZSTD_DCtx* framed_d = ZSTD_createDCtx();  // frame streams: zstd frames without magic number
    ZstdDecoder() { ZSTD_DCtx_setParameter(framed_d, ZSTD_d_format, ZSTD_f_zstd1_magicless); }
    ZstdDecoder(const ZstdDecoder&) = delete;
    ZstdDecoder& operator=(const ZstdDecoder&) = delete;
    ~ZstdDecoder() {
        ZSTD_freeDCtx(d);
        ZSTD_freeDCtx(framed_d);
    }
};

/// This thread's contexts, created on its first decode.
inline ZstdDecoder& thread_zstd() {
    thread_local ZstdDecoder zstd;
    return zstd;
}

/// Decompresses a zstd frame block by block, straight into `dst`, as far as asked.
class ZstdPrefix {
public:
    ZstdPrefix(ZSTD_DCtx* d, const std::uint8_t* src, std::size_t src_size, std::uint8_t* dst, std::size_t capacity,
               const ByteReader& errors)
        : d_(d), src_(src), src_size_(src_size), dst_(dst), capacity_(capacity), errors_(errors) {
        if (ZSTD_isError(ZSTD_decompressBegin(d_))) fail();
    }
    /// At least the first `bytes` bytes are decoded.
    void ensure(std::size_t bytes) {
        while (out_ < bytes && !done_) step();
        if (out_ < bytes) fail();
    }
    /// Everything is decoded; the frame fills `capacity` and the source exactly.
    void finish() {
        while (!done_) step();
        if (out_ != capacity_ || in_ != src_size_) fail();
    }

private:
    void step() {
        const std::size_t want = ZSTD_nextSrcSizeToDecompress(d_);
        if (want == 0) {
            done_ = true;
            return;
        }
        if (want > src_size_ - in_) fail();
        const std::size_t got = ZSTD_decompressContinue(d_, dst_ + out_, capacity_ - out_, src_ + in_, want);
        if (ZSTD_isError(got)) fail();
        in_ += want;
        out_ += got;
    }
    [[noreturn]] void fail() const { errors_.fail("pred unit's entropy stream is corrupt"); }

    ZSTD_DCtx* d_;
    const std::uint8_t* src_;
    std::size_t src_size_;
    std::uint8_t* dst_;
    std::size_t capacity_;
    const ByteReader& errors_;
    std::size_t in_ = 0, out_ = 0;
    bool done_ = false;
};

}  // namespace loopfield::detail::pred
