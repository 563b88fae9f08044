// Shared by the fuzz targets: a per-process temporary file for the path-based readers, and
// the rule every target checks.
//
// The rule: a reader given any bytes either succeeds or throws loopfield::Error. The targets
// catch loopfield::Error only. Any other exception is left uncaught on purpose: the C++ runtime
// then terminates at the throw itself (no handler is found, so nothing is unwound), and the
// sanitizer's stack shows the throwing frame (std::terminate -> abort -> "deadly signal").
#pragma once

#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "loopfield/sampler.hpp"
#include "loopfield/error.hpp"

namespace loopfield::fuzz {

/// A private directory holding one file, written anew for every input: under
/// $LOOPFIELD_FUZZ_TMPDIR, else /dev/shm when there is one (memory), else $TMPDIR or /tmp.
/// The old file is unlinked first: truncating and rewriting a file on ext4 flushes it to the
/// disk at close (auto_da_alloc), which made a run 20x slower.
class TempFile {
public:
    explicit TempFile(const char* name) {
        const char* tmp = std::getenv("LOOPFIELD_FUZZ_TMPDIR");
        if (!tmp || !*tmp) tmp = ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : std::getenv("TMPDIR");
        std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/loopfield-fuzz-XXXXXX";
        if (!::mkdtemp(templ.data())) {
            std::perror("mkdtemp");
            std::abort();
        }
        dir_ = templ;
        path_ = dir_ + "/" + name;
    }
    ~TempFile() {
        std::remove(path_.c_str());
        ::rmdir(dir_.c_str());
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;

    /// Writes the input as the whole file and returns its path.
    const std::string& write(const std::uint8_t* data, std::size_t size) {
        std::remove(path_.c_str());
        std::FILE* f = std::fopen(path_.c_str(), "wb");
        if (!f || (size && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
            std::perror(path_.c_str());
            std::abort();
        }
        return path_;
    }
    const std::string& path() const { return path_; }
    const std::string& dir() const { return dir_; }

private:
    std::string dir_, path_;
};

/// The one temporary file of this process (destroyed at exit, so the directory goes too).
inline TempFile& temp_file(const char* name) {
    static TempFile file(name);
    return file;
}

/// Reads little-endian values from the input, zero past its end.
class Bytes {
public:
    Bytes(const std::uint8_t* data, std::size_t size) : p_(data), end_(data + size) {}
    std::uint8_t u8() { return p_ < end_ ? *p_++ : 0; }
    std::uint32_t u32() {
        std::uint32_t v = 0;
        for (int i = 0; i < 4; ++i) v |= std::uint32_t(u8()) << (8 * i);
        return v;
    }
    double f64() {
        std::uint64_t v = 0;
        for (int i = 0; i < 8; ++i) v |= std::uint64_t(u8()) << (8 * i);
        double d;
        std::memcpy(&d, &v, 8);
        return d;
    }
    std::size_t left() const { return std::size_t(end_ - p_); }
    std::string rest() {
        std::string s(reinterpret_cast<const char*>(p_), left());
        p_ = end_;
        return s;
    }

private:
    const std::uint8_t* p_;
    const std::uint8_t* end_;
};

/// True when $LOOPFIELD_FUZZ_SKIP (a comma-separated list) names `what`: lets a fuzz run step
/// around a known, reported bug that every input would hit (e.g. "sampler-nan"), so that it
/// finds the next one. The ctest runs never set it: a known bug fails them until it is fixed.
inline bool skip(const char* what) {
    const char* list = std::getenv("LOOPFIELD_FUZZ_SKIP");
    if (!list) return false;
    const std::string l = std::string(",") + list + ",";
    return l.find(std::string(",") + what + ",") != std::string::npos;
}

/// The known bug "sampler-nan" (core/runtime/src/field/sampler.cpp): a NaN continuous index reaches
/// int(u) (UBSan float-cast-overflow). Besides non-finite batch points (prefetch_point) it fires
/// on finite points when 1 / voxel size overflows (a subnormal h: 0 * inf in locate/axis) and,
/// in a batch, when the grid's corners are beyond float range (prefetch_point's float index).
/// True when the Sampler may be used without meeting it.
inline bool sampler_clear_of_known_nan(const double lo[3], const double hi[3], double h) {
    if (!skip("sampler-nan")) return true;
    for (int a = 0; a < 3; ++a)
        if (!(std::abs(lo[a]) < 1e38 && std::abs(hi[a]) < 1e38)) return false;
    return 1.0 / h < 1e38 && h < 1e38;
}

/// The known bug "layout-overflow" (core/runtime/src/asset/asset.cpp, make_layout): ceil(n / B) and
/// ceil(K / G) computed as (n + B - 1) / B in int overflow for a header's dims or K near
/// INT_MAX (UBSan signed-integer-overflow), before the unit count is checked. True when the
/// .lfld header at `data` is clear of it.
inline bool lfld_clear_of_layout_overflow(const std::uint8_t* data, std::size_t size) {
    if (!skip("layout-overflow") || size < 40) return true;
    for (std::size_t off = 24; off <= 36; off += 4) {
        std::int32_t v;
        std::memcpy(&v, data + off, 4);
        if (v > 0x7fffffff - 64) return false;
    }
    return true;
}

/// A broken promise that is no crash by itself (a wrong result): report and stop, so the
/// input is kept as a crash artifact.
[[noreturn]] inline void bug(const std::string& what) {
    std::fprintf(stderr, "loopfield fuzz: BUG: %s\n", what.c_str());
    std::abort();
}

}  // namespace loopfield::fuzz
