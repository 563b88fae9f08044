// `pred`'s reconstruction kernels: SSE2 loads, stores and spatial predictions of one voxel's
// three components at a time, and int8 codes as floats (the scalar predictions they match are
// predict_one in pred_common.hpp); the scan for special codes; and, in pred_kernels.cpp, the
// loops over whole rows and frames: spatial prediction of a contiguous row, time prediction of
// a frame's details.
#pragma once

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "pred_common.hpp"

// For the predictors and the scan the compiler would call out of line (GCC did, for
// GeneralTapSse and the cubic predict_sse: 2-4 % of a decode_frame each).
#if defined(__GNUC__)
#define LOOPFIELD_ALWAYS_INLINE __attribute__((always_inline)) inline
#elif defined(_MSC_VER)
#define LOOPFIELD_ALWAYS_INLINE __forceinline
#else
#define LOOPFIELD_ALWAYS_INLINE inline
#endif

namespace loopfield::detail::pred {

/// Calls f(j) for each j < n, in increasing order, where codes[j] is a special code (one that
/// goes to the side streams: code_varint or code_exact), sixteen codes at a time.
template <class F>
LOOPFIELD_ALWAYS_INLINE void for_each_special(const std::int8_t* codes, std::size_t n, F&& f) {
    std::size_t j = 0;
#if defined(__SSE2__)
    const __m128i above = _mm_set1_epi8(std::int8_t(code_exact + 1));
    for (; j + 16 <= n; j += 16) {
        const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(codes + j));
        for (unsigned m = unsigned(_mm_movemask_epi8(_mm_cmplt_epi8(c, above))); m != 0; m &= m - 1) {
#if defined(__GNUC__)
            f(j + std::size_t(__builtin_ctz(m)));
#else
            unsigned b = 0;
            while (((m >> b) & 1u) == 0) ++b;
            f(j + b);
#endif
        }
    }
#endif
    for (; j < n; ++j)
        if (codes[j] <= code_exact) f(j);
}

/// A frame's details from its time prediction and its codes `c` (null: all zero), float by
/// float: prediction + float(c) * twoe, the prediction being 0.5 (lo + hi), lo (hi null) or 0
/// (lo null too); with all codes zero, the prediction alone. The arrays do not overlap.
void time_details(float* d, const float* lo, const float* hi, const std::int8_t* c, float twoe, std::size_t n);

/// A contiguous row of `n` floats at `a`: each float its spatial prediction by tap t
/// (predict_one's, from other rows, `unit` floats per position away) plus its code's bin,
/// float(code) * twoe, or plus its detail. Special codes are taken as bins: the caller then
/// writes their values.
void predict_row(float* a, std::size_t n, std::ptrdiff_t unit, const Tap& t, const std::int8_t* codes, float twoe);
void predict_row(float* a, std::size_t n, std::ptrdiff_t unit, const Tap& t, const float* details);

#if defined(__SSE2__)
/// A voxel's three floats (lane 3 zero). A four-float load that overlaps the voxel stored
/// just before would wait for that store (store forwarding fails): left neighbours along x.
/// Floats are only 4-byte aligned, so the first two go through memcpy (a double read at a
/// misaligned address is undefined behaviour; compilers make the memcpy one movsd/movq, as
/// _mm_load_sd was, with the same bits).
inline __m128 load3(const float* p) {
    double xy;
    std::memcpy(&xy, p, sizeof xy);
    return _mm_movelh_ps(_mm_castpd_ps(_mm_set_sd(xy)), _mm_load_ss(p + 2));
}

// Lane c holds component c of a voxel; lane 3 is the next float, ignored (the buffers
// are padded so that it can be read at the last voxel).
// `step`: floats to the neighbours at +-s (linear, cubic), or to the copied one (copy). Along x
// the far left neighbour's fourth float is the voxel stored just before: three-float load.
template <Kind K, bool AlongX>
LOOPFIELD_ALWAYS_INLINE __m128 predict_sse(const float* a, std::ptrdiff_t step) {
    if constexpr (K == Kind::cubic) {
        const __m128 nine = _mm_set1_ps(9.0f);
        const __m128 far = AlongX ? load3(a - 3 * step) : _mm_loadu_ps(a - 3 * step);
        __m128 v = _mm_xor_ps(far, _mm_set1_ps(-0.0f));  // exact negation
        v = _mm_add_ps(v, _mm_mul_ps(nine, _mm_loadu_ps(a - step)));
        v = _mm_add_ps(v, _mm_mul_ps(nine, _mm_loadu_ps(a + step)));
        v = _mm_sub_ps(v, _mm_loadu_ps(a + 3 * step));
        return _mm_mul_ps(v, _mm_set1_ps(0.0625f));
    } else if constexpr (K == Kind::linear) {
        return _mm_mul_ps(_mm_set1_ps(0.5f), _mm_add_ps(_mm_loadu_ps(a - step), _mm_loadu_ps(a + step)));
    } else {
        static_assert(K == Kind::copy, "general taps have their own row");
        return _mm_loadu_ps(a + step);
    }
}

/// A general tap's prediction, its weights broadcast and offsets scaled once. Taps are ordered
/// left to right: the first (and the second, when three or four lie around the point) are on the
/// left, where along x the far left neighbour's fourth float may be the voxel stored just before.
template <bool AlongX>
struct GeneralTapSse {
    GeneralTapSse(const Tap& t, std::ptrdiff_t unit) : taps(t.taps) {
        for (int k = 0; k < 4; ++k) w[k] = _mm_set1_ps(t.w[k]), o[k] = t.off[k] * unit;
    }
    LOOPFIELD_ALWAYS_INLINE __m128 operator()(const float* p) const {
        auto left = [](const float* q) { return AlongX ? load3(q) : _mm_loadu_ps(q); };
        __m128 v = _mm_mul_ps(w[0], left(p + o[0]));
        v = _mm_add_ps(v, _mm_mul_ps(w[1], o[1] < 0 ? left(p + o[1]) : _mm_loadu_ps(p + o[1])));
        if (taps > 2) v = _mm_add_ps(v, _mm_mul_ps(w[2], _mm_loadu_ps(p + o[2])));
        if (taps > 3) v = _mm_add_ps(v, _mm_mul_ps(w[3], _mm_loadu_ps(p + o[3])));
        return v;
    }
    __m128 w[4];
    std::ptrdiff_t o[4];
    int taps;
};

/// Stores lanes 0-2 (the voxel), leaving the next float alone.
inline void store3(float* p, __m128 v) {
    _mm_storel_pi(reinterpret_cast<__m64*>(p), v);
    _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
}

/// Four int8 codes as floats (for a voxel: its three, and the next byte, ignored).
inline __m128 codes_to_floats(const std::int8_t* c) {
    int bytes;
    std::memcpy(&bytes, c, 4);
    __m128i b = _mm_cvtsi32_si128(bytes);
    b = _mm_unpacklo_epi8(b, b);
    b = _mm_unpacklo_epi16(b, b);
    return _mm_cvtepi32_ps(_mm_srai_epi32(b, 24));
}
#endif

}  // namespace loopfield::detail::pred
