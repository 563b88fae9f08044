// `pred`'s side values: the bin indices (varint stream) and exact values (float32 stream) that
// a frame's special codes stand for, read in code order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "bytes.hpp"

namespace loopfield::detail::pred {

/// A special code's side value: a bin index (code_varint) or an exact value (code_exact).
struct SpecialValue {
    std::size_t index = 0;  // among the frame's codes
    bool is_bin = false;
    std::int64_t bin = 0;
    float exact = 0.0f;
};

/// Where a frame's side values come from: its own streams (framed units) or the unit's
/// shared ones (single-stream units, read in step with the codes).
struct SideStreams {
    ByteReader varints;
    const std::uint8_t* exacts;
    std::size_t exact_count, exact_index = 0;
};

/// Reads the side values of a frame's special codes from `side`, in code order, into
/// `specials` (bins checked within the encoder's range, exact values finite).
void read_specials(const std::int8_t* ci, std::size_t n, SideStreams& side, std::vector<SpecialValue>& specials);

}  // namespace loopfield::detail::pred
