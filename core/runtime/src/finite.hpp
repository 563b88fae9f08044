// loopfield — the finiteness test behind validate_frame, for loops that check frames in parts.
// Private to core.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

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

}  // namespace loopfield::detail
