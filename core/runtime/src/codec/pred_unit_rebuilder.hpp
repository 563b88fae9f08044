// `pred`'s unit rebuilder: the frames of one unit rebuilt in coding order from each frame's
// codes and side values, predicted in time from the frames before them (from their
// reconstructions before format 1.3, from their details since) and in space by the spatial
// decoder; and the per-thread scratch it works in.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "bytes.hpp"
#include "pred_common.hpp"
#include "pred_side_values.hpp"
#include "pred_space_decoder.hpp"
#include "unit_codec.hpp"

namespace loopfield::detail::pred {

struct DecodeScratch {
    std::vector<float> frames;   // of the frames others depend on, AoS [t][voxel][3]: reconstruction (details in 1.3)
    std::vector<float> rr;       // one frame's spatial residual (reconstruction in 1.3)
    std::vector<float> details;  // one frame's details (1.3)
    std::vector<std::uint8_t> raw;
    std::vector<SpecialValue> specials;                 // of the frame being decoded
    std::vector<std::pair<std::size_t, float>> exacts;  // (float index in the frame, value)
};

/// Makes `v` hold at least n elements. Never shrinks: units differ in size, and growing back
/// after a shrink would zero-fill the tail on every larger unit (2 % of a decode_frame).
template <class T>
void reserve_scratch(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
}

/// Rebuilds the frames of one unit, in coding order, from each frame's codes and side values:
/// a requested frame straight into `out`, a frame others depend on into the frame store.
class UnitRebuilder {
public:
    /// `details`: format 1.3's time prediction, of the frames' details rather than of their
    /// reconstruction.
    UnitRebuilder(const UnitShape& shape, SpaceScheme scheme, bool details, const TimeOrder& to,
                  const std::uint8_t* flags, float abs_bound, float* out, const OutLayout& layout, int only_frame,
                  DecodeScratch& s, const ByteReader& errors);

    /// Frame t from its codes `ci` (null: all zero) and the side values of its special codes,
    /// read into the scratch's `specials` by read_specials.
    void frame(int t, const std::int8_t* ci);

    /// Format 1.3: frame t's details live at `store` (n floats and 4 to read past), not in the
    /// scratch: details kept from an earlier decode, or to be kept for a later one.
    void place_details(int t, float* store) { details_of_[t] = store; }

private:
    /// The side value of the special code `code` at `index` among the frame's codes, which
    /// read_specials must have read for it.
    const SpecialValue& special_at(std::size_t index, std::int8_t code) const;

    /// Format 1.3: a frame's details are its time prediction (the mean of the details of the
    /// frames it is predicted from, or a copy of one) plus its codes' bins; its reconstruction
    /// is one spatial pass over them. A frame that is not output needs no spatial pass at all.
    void detail_frame(int t, const std::int8_t* ci);

    /// A reconstructed frame that others are predicted from: in the frame store (brick-local
    /// rows) or in `out` (the caller's layout).
    struct FrameRef {
        const float* base = nullptr;
        std::size_t row_stride = 0, slice_stride = 0;
        const float* row(int y, int z) const {
            return base + std::size_t(z) * slice_stride + std::size_t(y) * row_stride;
        }
        /// Float j of the frame in brick-local order (voxel j / 3, component j % 3).
        float at(std::size_t j, const UnitShape& u) const {
            const std::size_t v = j / 3, x = v % std::size_t(u.nx), yz = v / std::size_t(u.nx);
            return row(int(yz % std::size_t(u.ny)), int(yz / std::size_t(u.ny)))[3 * x + j % 3];
        }
    };
    /// Whether every frame lands in `out`, each in its own place.
    bool from_out() const { return only_frame_ < 0 && layout_.frame != 0; }
    FrameRef reference(int t) const {
        if (from_out()) return {out_ + std::size_t(t) * layout_.frame, layout_.row, layout_.slice};
        const std::size_t row = 3 * std::size_t(shape_.nx);
        return {&s_.frames[std::size_t(t) * n_], row, row * std::size_t(shape_.ny)};
    }

    const UnitShape& shape_;
    SpaceScheme scheme_;
    bool details_;
    const TimeOrder& to_;
    const std::uint8_t* flags_;
    float twoe_;
    float* out_;
    const OutLayout& layout_;
    int only_frame_;
    DecodeScratch& s_;
    const ByteReader& errors_;
    std::size_t n_;
    bool referenced_[64];     // frame t is some time-predicted frame's lo or hi
    float* details_of_[64];   // format 1.3: where frame t's details are (the scratch's frame store by default)
    static constexpr float zero_row_[3 * 64] = {};  // a residual row of the widest brick
};

}  // namespace loopfield::detail::pred
