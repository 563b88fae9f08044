#include "pred_unit_rebuilder.hpp"

#include <algorithm>
#include <cstring>

namespace loopfield::detail::pred {

UnitRebuilder::UnitRebuilder(const UnitShape& shape, SpaceScheme scheme, bool details, const TimeOrder& to,
                             const std::uint8_t* flags, float abs_bound, float* out, const OutLayout& layout,
                             int only_frame, DecodeScratch& s, const ByteReader& errors)
    : shape_(shape), scheme_(scheme), details_(details), to_(to), flags_(flags), twoe_(2.0f * abs_bound),
      out_(out), layout_(layout), only_frame_(only_frame), s_(s), errors_(errors), n_(3 * shape.voxels()) {
    reserve_scratch(s_.frames, shape.values() + 4);  // + 4: voxels are read four floats at a time
    reserve_scratch(s_.rr, n_ + 4);
    if (details_) reserve_scratch(s_.details, n_ + 4);
    std::fill(referenced_, referenced_ + 64, false);
    for (int t = 0; t < shape.nt; ++t) details_of_[t] = &s_.frames[std::size_t(t) * n_];
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        if (!flags[t] || to.lo[t] < 0) continue;
        referenced_[to.lo[t]] = true;
        if (to.hi[t] >= 0) referenced_[to.hi[t]] = true;
    }
}

void UnitRebuilder::frame(int t, const std::int8_t* ci) {
    if (flags_[t] && to_.lo[t] < 0) errors_.fail("pred unit predicts its first frame in time");
    if (details_) {
        detail_frame(t, ci);
        return;
    }
    const FrameRef lo = flags_[t] ? reference(to_.lo[t]) : FrameRef{};
    const FrameRef hi = flags_[t] && to_.hi[t] >= 0 ? reference(to_.hi[t]) : FrameRef{};
    s_.exacts.clear();
    // A whole-unit decode reads the frames later ones are predicted from back from `out`;
    // a one-frame decode keeps them in the frame store. Without time prediction the
    // residual is the reconstruction (0 + r == r: a decoded residual is never -0, and exact
    // values are stored as they are): a kept frame that is not output is decoded in place.
    float* keep = !from_out() && referenced_[t] && t != only_frame_ ? &s_.frames[std::size_t(t) * n_] : nullptr;
    float* dst_frame = t == only_frame_ || only_frame_ < 0 ? out_ + std::size_t(t) * layout_.frame : nullptr;
    const bool in_place = !flags_[t] && !dst_frame;
    float* rr = in_place ? keep : s_.rr.data();
    auto time_prediction = [&](std::size_t j) {
        return lo.base ? (hi.base ? 0.5f * (lo.at(j, shape_) + hi.at(j, shape_)) : lo.at(j, shape_)) : 0.0f;
    };
    // A special code's value, found by its index among the frame's codes.
    auto special = [&](float* a, float pred, std::int8_t code, std::size_t index) {
        const SpecialValue& v = special_at(index, code);
        if (v.is_bin) {
            *a = pred + float(int(v.bin)) * twoe_;
            return;
        }
        const std::size_t j = std::size_t(a - rr);
        *a = v.exact - time_prediction(j);
        s_.exacts.emplace_back(j, v.exact);
    };
    if (!ci) {
        if (in_place) std::fill(keep, keep + n_, 0.0f);
    } else if (!s_.specials.empty()) {
        SpaceDecoder<true, decltype(special)>(rr, ci, twoe_, special).run(shape_.nx, shape_.ny, shape_.nz, scheme_);
    } else {
        SpaceDecoder<false, decltype(special)>(rr, ci, twoe_, special).run(shape_.nx, shape_.ny, shape_.nz, scheme_);
    }
    // Reconstruction = time prediction + residual.
    if (in_place) return;
    for (int z = 0; z < shape_.nz; ++z)
        for (int y = 0; y < shape_.ny; ++y) {
            const std::size_t o =
                3 * (std::size_t(z) * std::size_t(shape_.ny) + std::size_t(y)) * std::size_t(shape_.nx);
            const std::size_t len = 3 * std::size_t(shape_.nx);
            float* d = dst_frame ? dst_frame + std::size_t(z) * layout_.slice + std::size_t(y) * layout_.row
                                 : keep + o;
            const float* q = ci ? rr + o : zero_row_;  // all codes zero: every residual row is zero
            if (hi.base) {
                const float *a = lo.row(y, z), *b = hi.row(y, z);
                for (std::size_t i = 0; i < len; ++i) d[i] = 0.5f * (a[i] + b[i]) + q[i];
            } else if (lo.base) {
                const float* a = lo.row(y, z);
                for (std::size_t i = 0; i < len; ++i) d[i] = a[i] + q[i];
            } else {
                for (std::size_t i = 0; i < len; ++i) d[i] = 0.0f + q[i];
            }
        }
    for (const auto& [j, e] : s_.exacts) {  // exactly, not rounded through the residual
        if (keep) keep[j] = e;
        if (dst_frame) {
            const std::size_t v = j / 3, x = v % std::size_t(shape_.nx), yz = v / std::size_t(shape_.nx);
            const std::size_t y = yz % std::size_t(shape_.ny), z = yz / std::size_t(shape_.ny);
            dst_frame[z * layout_.slice + y * layout_.row + 3 * x + j % 3] = e;
        }
    }
}

const SpecialValue& UnitRebuilder::special_at(std::size_t index, std::int8_t code) const {
    const auto it = std::lower_bound(s_.specials.begin(), s_.specials.end(), index,
                                     [](const SpecialValue& v, std::size_t i) { return v.index < i; });
    if (it == s_.specials.end() || it->index != index || (code == code_varint) != it->is_bin)
        errors_.fail("pred unit's side streams do not match its codes");
    return *it;
}

void UnitRebuilder::detail_frame(int t, const std::int8_t* ci) {
    const bool timed = flags_[t] != 0, output = t == only_frame_ || only_frame_ < 0;
    const float* lo = timed ? details_of_[to_.lo[t]] : nullptr;
    const float* hi = timed && to_.hi[t] >= 0 ? details_of_[to_.hi[t]] : nullptr;
    float* d = referenced_[t] ? details_of_[t] : timed ? s_.details.data() : nullptr;
    if (d) {
        time_details(d, lo, hi, ci, twoe_, n_);
        for (const SpecialValue& v : s_.specials) {  // an exact value's detail is its time prediction
            const std::size_t j = v.index;
            const float prediction = hi ? 0.5f * (lo[j] + hi[j]) : lo ? lo[j] : 0.0f;
            d[j] = prediction + (v.is_bin ? float(int(v.bin)) * twoe_ : 0.0f);
        }
    }
    if (!output) return;
    // Straight into `out` where the caller allows it, else brick-local and copied.
    float* const dst = out_ + std::size_t(t) * layout_.frame;
    const std::size_t local_row = 3 * std::size_t(shape_.nx);
    const std::size_t row = layout_.in_place ? layout_.row : local_row;
    const std::size_t slice = layout_.in_place ? layout_.slice : local_row * std::size_t(shape_.ny);
    float* recon = layout_.in_place ? dst : s_.rr.data();
    auto special = [&](float* a, float pred, std::int8_t code, std::size_t index) {
        const SpecialValue& v = special_at(index, code);
        *a = !v.is_bin ? v.exact : timed ? pred + d[index] : pred + float(int(v.bin)) * twoe_;
    };
    const bool checked = !s_.specials.empty();
    const int nx = shape_.nx, ny = shape_.ny, nz = shape_.nz;
    if (timed && checked)
        SpaceDecoder<true, decltype(special), float>(recon, d, twoe_, special, ci).run(nx, ny, nz, scheme_, row, slice);
    else if (timed)
        SpaceDecoder<false, decltype(special), float>(recon, d, twoe_, special).run(nx, ny, nz, scheme_, row, slice);
    else if (checked)
        SpaceDecoder<true, decltype(special)>(recon, ci, twoe_, special).run(nx, ny, nz, scheme_, row, slice);
    else if (ci)
        SpaceDecoder<false, decltype(special)>(recon, ci, twoe_, special).run(nx, ny, nz, scheme_, row, slice);
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y) {
            float* const to = dst + std::size_t(z) * layout_.slice + std::size_t(y) * layout_.row;
            if (!timed && !ci)  // all codes zero: every value is 0
                std::fill(to, to + local_row, 0.0f);
            else if (!layout_.in_place)
                std::memcpy(to, recon + std::size_t(z) * slice + std::size_t(y) * row, local_row * sizeof(float));
        }
}

}  // namespace loopfield::detail::pred
