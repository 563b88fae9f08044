#include "pred_kernels.hpp"

// The loops below are compiled once for AVX2 and once for the baseline, the one to run picked
// per CPU when the program loads (GCC and Clang on x86-64 ELF): float operations are the same
// in every lane width, without FMA, so both give the same bits. With AVX2 they take well under
// half the instructions (the time prediction alone was 15 % of a pred decode_frame).
// ThreadSanitizer instruments the resolver that picks the clone, and the resolver runs while the
// program is being relocated, before TSan's runtime is up (a crash at start): TSan builds keep the
// baseline loops.
#if defined(__SANITIZE_THREAD__)
#define LOOPFIELD_NO_CLONES
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define LOOPFIELD_NO_CLONES
#endif
#endif
#if defined(__x86_64__) && defined(__ELF__) && defined(__has_attribute) && !defined(LOOPFIELD_NO_CLONES)
#if __has_attribute(target_clones)
#define LOOPFIELD_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#endif
#endif
#ifndef LOOPFIELD_AVX2_CLONES
#define LOOPFIELD_AVX2_CLONES
#endif

namespace loopfield::detail::pred {

LOOPFIELD_AVX2_CLONES
void time_details(float* __restrict d, const float* __restrict lo, const float* __restrict hi,
                  const std::int8_t* __restrict c, float twoe, std::size_t n) {
    if (c) {
        if (hi)
            for (std::size_t j = 0; j < n; ++j) d[j] = 0.5f * (lo[j] + hi[j]) + float(c[j]) * twoe;
        else if (lo)
            for (std::size_t j = 0; j < n; ++j) d[j] = lo[j] + float(c[j]) * twoe;
        else
            for (std::size_t j = 0; j < n; ++j) d[j] = 0.0f + float(c[j]) * twoe;
    } else {
        if (hi)
            for (std::size_t j = 0; j < n; ++j) d[j] = 0.5f * (lo[j] + hi[j]);
        else if (lo)
            for (std::size_t j = 0; j < n; ++j) d[j] = lo[j];
        else
            for (std::size_t j = 0; j < n; ++j) d[j] = 0.0f;
    }
}

namespace {

inline float coefficient(std::int8_t code, float twoe) { return float(code) * twoe; }
inline float coefficient(float detail, float) { return detail; }

// The rows of one kind, neighbour rows apart from the row written (the predictions of
// predict_one, in its order of operations).
template <class Coef>
LOOPFIELD_ALWAYS_INLINE void cubic_row(float* __restrict a, const float* __restrict m3, const float* __restrict m1,
                                       const float* __restrict p1, const float* __restrict p3, std::size_t n,
                                       const Coef* __restrict c, float twoe) {
    for (std::size_t j = 0; j < n; ++j)
        a[j] = (-m3[j] + 9.0f * m1[j] + 9.0f * p1[j] - p3[j]) * 0.0625f + coefficient(c[j], twoe);
}
template <class Coef>
LOOPFIELD_ALWAYS_INLINE void linear_row(float* __restrict a, const float* __restrict m1, const float* __restrict p1,
                                        std::size_t n, const Coef* __restrict c, float twoe) {
    for (std::size_t j = 0; j < n; ++j) a[j] = 0.5f * (m1[j] + p1[j]) + coefficient(c[j], twoe);
}
template <class Coef>
LOOPFIELD_ALWAYS_INLINE void copy_row(float* __restrict a, const float* __restrict from, std::size_t n,
                                      const Coef* __restrict c, float twoe) {
    for (std::size_t j = 0; j < n; ++j) a[j] = from[j] + coefficient(c[j], twoe);
}
template <class Coef>
LOOPFIELD_ALWAYS_INLINE void general_row(float* __restrict a, const float* __restrict n0, const float* __restrict n1,
                                         const float* __restrict n2, const float* __restrict n3, const float* w,
                                         int taps, std::size_t n, const Coef* __restrict c, float twoe) {
    const float w0 = w[0], w1 = w[1], w2 = w[2], w3 = w[3];
    if (taps == 2)
        for (std::size_t j = 0; j < n; ++j) a[j] = (w0 * n0[j] + w1 * n1[j]) + coefficient(c[j], twoe);
    else if (taps == 3)
        for (std::size_t j = 0; j < n; ++j) a[j] = (w0 * n0[j] + w1 * n1[j] + w2 * n2[j]) + coefficient(c[j], twoe);
    else
        for (std::size_t j = 0; j < n; ++j)
            a[j] = (w0 * n0[j] + w1 * n1[j] + w2 * n2[j] + w3 * n3[j]) + coefficient(c[j], twoe);
}

template <class Coef>
LOOPFIELD_ALWAYS_INLINE void predict_row_of(float* a, std::size_t n, std::ptrdiff_t unit, const Tap& t, const Coef* c,
                                            float twoe) {
    const std::ptrdiff_t s = std::ptrdiff_t(t.s) * unit;
    switch (t.kind) {
        case Kind::cubic: cubic_row(a, a - 3 * s, a - s, a + s, a + 3 * s, n, c, twoe); break;
        case Kind::linear: linear_row(a, a - s, a + s, n, c, twoe); break;
        case Kind::copy: copy_row(a, a + t.off[0] * unit, n, c, twoe); break;
        case Kind::general: {
            const float* at[4];  // unused taps point at the first one: never read
            for (int k = 0; k < 4; ++k) at[k] = a + (k < t.taps ? t.off[k] : t.off[0]) * unit;
            general_row(a, at[0], at[1], at[2], at[3], t.w, t.taps, n, c, twoe);
            break;
        }
    }
}

}  // namespace

LOOPFIELD_AVX2_CLONES
void predict_row(float* a, std::size_t n, std::ptrdiff_t unit, const Tap& t, const std::int8_t* codes, float twoe) {
    predict_row_of(a, n, unit, t, codes, twoe);
}

LOOPFIELD_AVX2_CLONES
void predict_row(float* a, std::size_t n, std::ptrdiff_t unit, const Tap& t, const float* details) {
    predict_row_of(a, n, unit, t, details, 0.0f);
}

}  // namespace loopfield::detail::pred
