// loopfield — the finiteness test behind validate_frame, and validate_frame with that test split
// over a ThreadPool's threads. Private to core.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "loopfield/grid.hpp"
#include "parallel.hpp"

namespace loopfield::detail {

/// Whether every one of `count` floats is finite: a float is not when its exponent bits are all
/// ones. Tested without branches, so the compiler vectorizes the loop.
inline bool all_finite(const float* values, std::size_t count) {
    std::uint32_t bad = 0;
    for (std::size_t i = 0; i < count; ++i) {
        std::uint32_t bits;
        std::memcpy(&bits, values + i, sizeof bits);
        bad |= std::uint32_t((bits & 0x7f800000u) == 0x7f800000u);
    }
    return bad == 0;
}

/// validate_frame for frames checked on a hot path: the finiteness test runs on `pool`'s threads,
/// and validate_frame itself is called only to name what is wrong (the size, or the first bad voxel).
inline void validate_frame(ThreadPool& pool, const Grid& grid, const Frame& frame, const std::string& what) {
    std::atomic<bool> valid{frame.size() == grid.voxel_count()};
    if (valid)
        pool.for_chunks(frame.size(), [&](std::size_t v0, std::size_t v1) {
            if (!all_finite(&frame[v0].x, 3 * (v1 - v0))) valid = false;
        });
    if (!valid) loopfield::validate_frame(grid, frame, what);
}

}  // namespace loopfield::detail
