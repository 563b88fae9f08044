// Encoding of one unit (one brick x one frame group), every codec; the shapes and modes are the
// runtime's (codec/unit_codec.hpp), whose decoders the encoder verifies each unit with.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/unit_codec.hpp"
#include "loopfield/codec.hpp"

namespace loopfield::detail {

/// Encodes `in` (contiguous float32, order [t][z][y][x][component], the unit's extent)
/// by `codec`, each component within `abs_bound` (ignored by raw and half). Appends the
/// payload to `out` and returns its mode. A lossy codec may return `constant` when every
/// value lies within the bound of one vector. The caller verifies by decoding.
UnitMode encode_unit(Codec codec, const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                     std::vector<std::uint8_t>& out);

/// The exact fallback (and raw) payload of `in`.
void encode_exact(const float* in, const UnitShape& shape, std::vector<std::uint8_t>& out);

// Codec encoders (one file each).
void pred_encode(const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                 std::vector<std::uint8_t>& out);
void zfp_encode(bool four_d, const float* in, const UnitShape& shape, double accuracy,
                std::vector<std::uint8_t>& out);

}  // namespace loopfield::detail
