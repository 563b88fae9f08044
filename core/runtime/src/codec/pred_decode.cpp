// `pred`'s decoder: a unit's frames rebuilt from their zstd streams, in the coding order of
// pred_common.hpp, with SSE2 kernels for the spatial predictions.
#define ZSTD_STATIC_LINKING_ONLY  // magicless frames and the block-by-block API: zstd is linked statically
#include <zstd.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

// For the per-row predictors the compiler would call out of line (GCC did: 2-4 % of a decode_frame).
#if defined(__GNUC__)
#define LOOPFIELD_ALWAYS_INLINE __attribute__((always_inline)) inline
#elif defined(_MSC_VER)
#define LOOPFIELD_ALWAYS_INLINE __forceinline
#else
#define LOOPFIELD_ALWAYS_INLINE inline
#endif

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "bytes.hpp"
#include "loopfield/error.hpp"
#include "pred_common.hpp"

namespace loopfield::detail {

using namespace pred;

namespace {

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
thread_local ZstdDecoder zstd;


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
inline __m128 predict_sse(const float* a, std::ptrdiff_t step) {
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

/// The spatial scheme of a unit's codes, by format: 1.0 (plain taps, z then y then x at each
/// level), 1.1 (faces, z then y then x) and 1.2 (faces, x then y then z: traverse_space).
enum class SpaceScheme { plain_zyx, faces_zyx, faces_xyz };

/// Spatial reconstruction of one frame (AoS: its residual before format 1.3, its values since)
/// from its codes or details, in the order of its scheme, with the branches on the
/// interpolation kind hoisted out of the rows.
/// `Checked`: the frame has codes that go to the side streams, handled by special(value
/// pointer, prediction, code, code index); otherwise every code is a bin index.
template <bool Checked, class Special, class Coef = std::int8_t>
class SpaceDecoder {
public:
    /// `coefs`: the frame's codes (Coef int8: bin indices) or its details (Coef float, format
    /// 1.3's time-predicted frames); with details, `codes` tells where the special codes are.
    SpaceDecoder(float* rr, const Coef* coefs, float twoe, Special& special, const std::int8_t* codes = nullptr)
        : rr_(rr), ci_(coefs), codes_(coefs), twoe_(twoe), special_(special), special_codes_(codes) {
        if constexpr (std::is_same_v<Coef, std::int8_t>) special_codes_ = coefs;
    }

    /// `row`, `slice`: floats between rows and slices of rr (0: nx x ny x nz packed).
    void run(int nx, int ny, int nz, SpaceScheme scheme, std::size_t row = 0, std::size_t slice = 0) {
        const SpacePlan plan = space_plan(nx, ny, nz, scheme != SpaceScheme::plain_zyx);
        for (int c = 0; c < 3; ++c) value(rr_ + c, 0.0f, ci_ + c);
        ci_ += 3;
        sy_ = row ? std::ptrdiff_t(row) : 3 * std::ptrdiff_t(nx);
        sz_ = slice ? std::ptrdiff_t(slice) : sy_ * ny;
        // A voxel coded at a level depends only on voxels known before it (and special codes are
        // looked up by their index), so the rows of one tap are done together, whatever the code
        // order, with the tap held in registers. Along z and y one tap serves whole rows of known
        // x: evenly spaced, then the far face; in format 1.2's order these rows are every x at
        // the finest level (3/4 of a brick's voxels) and contiguous.
        for (int l = 0; l < plan.x.levels(); ++l) {
            if (scheme == SpaceScheme::faces_xyz) {
                const KnownX after(plan.x.known_after(l), plan.x.uniform_after(l));
                x_pass(plan.x, l, plan.z.known_before(l), plan.y.known_before(l));
                y_pass(plan.y.coded(l), plan.z.known_before(l), after);
                z_pass(plan.z.coded(l), plan.y.known_after(l), after);
            } else {
                const KnownX before(plan.x.known_before(l), plan.x.uniform_before(l));
                z_pass(plan.z.coded(l), plan.y.known_before(l), before);
                y_pass(plan.y.coded(l), plan.z.known_after(l), before);
                x_pass(plan.x, l, plan.z.known_after(l), plan.y.known_after(l));
            }
        }
    }

private:
    /// Known positions on x: the first `even` evenly spaced, then (at most one) the far face.
    struct KnownX {
        KnownX(const std::vector<int>& positions, int evenly_spaced)
            : xs(positions), even(evenly_spaced), tail(std::size_t(evenly_spaced) < positions.size()),
              contiguous(!tail && even > 1 && xs[1] == 1) {}
        const std::vector<int>& xs;
        int even;
        bool tail;
        bool contiguous;  // every x: a row is 3 nx consecutive floats
    };
    /// Points coded along z at the taps tz, in rows of known x at the known y; codes in order
    /// z, y, x.
    void z_pass(const std::vector<Tap>& tz, const std::vector<int>& ys, const KnownX& xr) {
        const std::size_t x_codes = 3 * xr.xs.size();
        for (const Tap& t : tz)
            by_kind(t, [&](auto kind) {
                known_x_rows<kind.value>(t, rr_ + t.pos * sz_, ys.data(), ys.size(), sy_, sz_, xr, ci_, x_codes);
            });
    }
    /// Points coded along y at the taps ty, in rows of known x at the known z; codes in order
    /// z, y, x, done y first.
    void y_pass(const std::vector<Tap>& ty, const std::vector<int>& zs, const KnownX& xr) {
        const std::size_t x_codes = 3 * xr.xs.size();
        const Coef* codes = ci_;
        for (std::size_t j = 0; j < ty.size(); ++j)
            by_kind(ty[j], [&](auto kind) {
                known_x_rows<kind.value>(ty[j], rr_ + ty[j].pos * sy_, zs.data(), zs.size(), sz_, sy_, xr,
                                         codes + j * x_codes, ty.size() * x_codes);
            });
        ci_ = codes + zs.size() * ty.size() * x_codes;
    }
    /// Points coded along x at level l, in every row of the known z and y: runs of the same
    /// evenly spaced kind, and each general tap alone.
    void x_pass(const AxisPlan& px, int l, const std::vector<int>& zs, const std::vector<int>& ys) {
        const std::vector<Tap>& tx = px.coded(l);
        const std::size_t per_row = 3 * tx.size();
        const Coef* codes = ci_;
        for (const AxisPlan::Run& run : px.runs(l)) {
            const Tap& t = tx[run.first];
            by_kind(t, [&](auto kind) { x_run<kind.value>(t, run, zs, ys, codes, per_row); });
        }
        ci_ = codes + per_row * zs.size() * ys.size();
    }
    template <Kind K>
    struct KindTag {
        static constexpr Kind value = K;
    };
    /// Calls f(KindTag<t.kind>{}): one switch per tap, its rows compiled for its kind.
    template <class F>
    static void by_kind(const Tap& t, F&& f) {
        switch (t.kind) {
            case Kind::cubic: f(KindTag<Kind::cubic>{}); break;
            case Kind::linear: f(KindTag<Kind::linear>{}); break;
            case Kind::copy: f(KindTag<Kind::copy>{}); break;
            case Kind::general: f(KindTag<Kind::general>{}); break;
        }
    }
    /// The rows of known x at tap t (coded along z or y, neighbours `unit` floats per position),
    /// one per `outer` position (`outer_stride` floats apart); the first row's codes at `codes`,
    /// the next ones `codes_stride` further. Leaves ci_ after the last row's codes.
    template <Kind K>
    void known_x_rows(const Tap& t, float* base, const int* outer, std::size_t outer_count,
                      std::ptrdiff_t outer_stride, std::ptrdiff_t unit, const KnownX& xr, const Coef* codes,
                      std::size_t codes_stride) {
        const std::ptrdiff_t vstep = xr.even > 1 ? 3 * std::ptrdiff_t(xr.xs[1]) : 0;
        for (std::size_t i = 0; i < outer_count; ++i, codes += codes_stride) {
            float* first = base + outer[i] * outer_stride;
            ci_ = codes;
            if (xr.contiguous)
                contiguous_row<K>(t, first, 3 * std::size_t(xr.even), unit);
            else
                row<K, false>(t, first, vstep, xr.even, unit, xr.tail ? first + 3 * xr.xs.back() : nullptr);
        }
    }
    /// A row of every x: `floats` consecutive values, each predicted by tap t from its
    /// neighbours `unit` floats per position (other rows), four at a time.
    template <Kind K>
    void contiguous_row(const Tap& t, float* a, std::size_t floats, std::ptrdiff_t unit) {
        const Coef* c = ci_;
        std::size_t j = 0;
#if defined(__SSE2__)
        const __m128 twoe = _mm_set1_ps(twoe_);
        if constexpr (K == Kind::general) {
            const GeneralTapSse<false> predict(t, unit);
            for (; j + 4 <= floats; j += 4) store_values<4>(a + j, predict(a + j), c + j, twoe, true);
        } else {
            const std::ptrdiff_t step = K == Kind::copy ? t.off[0] * unit : std::ptrdiff_t(t.s) * unit;
            for (; j + 4 <= floats; j += 4) store_values<4>(a + j, predict_sse<K, false>(a + j, step), c + j, twoe, true);
        }
#endif
        for (; j < floats; ++j) value(a + j, predict_one<K>(a + j, unit, t), c + j);
        ci_ = c + floats;
    }
    static bool special_code(std::int8_t c) { return c <= code_exact; }
    /// The code at a coefficient.
    std::int8_t code_at(const Coef* c) const { return special_codes_[c - codes_]; }
    void value(float* a, float pred, const Coef* coef) {
        if (Checked && special_code(code_at(coef)))
            special_(a, pred, code_at(coef), std::size_t(coef - codes_));
        else if constexpr (std::is_same_v<Coef, float>)
            *a = pred + *coef;
        else
            *a = pred + float(*coef) * twoe_;
    }
#if defined(__SSE2__)
    /// Stores `Values` floats (3: a voxel, 4: four of a contiguous row): prediction p plus their
    /// codes' bins or their details; special codes through special_. `wide`: the float after a voxel is free (a
    /// voxel coded later), so one store will do.
    template <int Values>
    void store_values(float* a, __m128 p, const Coef* c, __m128 twoe, bool wide) {
        __m128 v;
        if constexpr (std::is_same_v<Coef, float>)
            v = _mm_add_ps(p, _mm_loadu_ps(c));
        else
            v = _mm_add_ps(p, _mm_mul_ps(codes_to_floats(c), twoe));
        if (Values == 4 || wide)
            _mm_storeu_ps(a, v);
        else
            store3(a, v);
        if constexpr (Checked) {
            bool any = false;
            for (int k = 0; k < Values; ++k) any |= special_code(code_at(c + k));
            if (!any) return;
            float pred[4];
            _mm_storeu_ps(pred, p);
            for (int k = 0; k < Values; ++k)
                if (special_code(code_at(c + k))) special_(a + k, pred[k], code_at(c + k), std::size_t(c + k - codes_));
        }
    }
#endif
    /// One run of x taps in every row of the pass; the rows' codes are `per_row` apart.
    template <Kind K>
    void x_run(const Tap& t, const AxisPlan::Run& run, const std::vector<int>& zs, const std::vector<int>& ys,
               const Coef* codes, std::size_t per_row) {
        const std::ptrdiff_t vstep = 6 * std::ptrdiff_t(t.s);
        const Coef* ci = codes + 3 * run.first;
        for (const int z : zs)
            for (const int y : ys) {
                ci_ = ci;
                row<K, true>(t, rr_ + y * sy_ + z * sz_ + 3 * t.pos, vstep, run.count, 3);
                ci += per_row;
            }
    }
    /// `count` voxels `vstep` floats apart from `a`, then the one at `tail` (if any), each
    /// predicted by tap t with neighbours `unit` floats per position, along x or (a row of
    /// known x) along z or y. In such a row the float after each voxel but the last belongs
    /// to a voxel of odd x, coded later and read by nobody before: its store may cover it.
    template <Kind K, bool AlongX>
    void row(const Tap& t, float* a, std::ptrdiff_t vstep, int count, std::ptrdiff_t unit, float* tail = nullptr) {
        const Coef* ci = ci_;
        auto each = [&](auto&& one) {
            for (int v = 0; v < count; ++v, a += vstep, ci += 3) one(a, ci, !AlongX && v + 1 < count);
            if (tail) one(tail, ci, false), ci += 3;
            ci_ = ci;
        };
#if defined(__SSE2__)
        if constexpr (K == Kind::general) {  // a local copy of the tap: the stores may alias anything
            const __m128 twoe = _mm_set1_ps(twoe_);
            const GeneralTapSse<AlongX> predict(t, unit);
            each([&](float* p, const Coef* c, bool wide) { store_values<3>(p, predict(p), c, twoe, wide); });
            return;
        }
        if constexpr (K != Kind::general) {  // a voxel's three components in one register
            const __m128 twoe = _mm_set1_ps(twoe_);
            const std::ptrdiff_t step = K == Kind::copy ? t.off[0] * unit : std::ptrdiff_t(t.s) * unit;
            each([&](float* p, const Coef* c, bool wide) {
                store_values<3>(p, predict_sse<K, AlongX>(p, step), c, twoe, wide);
            });
            return;
        }
#endif
        each([&](float* p, const Coef* c, bool) {
            const float p0 = predict_one<K>(p, unit, t), p1 = predict_one<K>(p + 1, unit, t),
                        p2 = predict_one<K>(p + 2, unit, t);
            value(p, p0, c);
            value(p + 1, p1, c + 1);
            value(p + 2, p2, c + 2);
        });
    }

    float* rr_;
    std::ptrdiff_t sy_ = 0, sz_ = 0;  // floats between rows, slices
    const Coef* ci_;     // the next row's coefficients
    const Coef* codes_;  // the frame's first coefficient
    float twoe_;
    Special& special_;
    const std::int8_t* special_codes_;  // the frame's codes, where Checked looks for special ones
};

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

/// A special code's side value: a bin index (code_varint) or an exact value (code_exact).
struct SpecialValue {
    std::size_t index = 0;  // among the frame's codes
    bool is_bin = false;
    std::int64_t bin = 0;
    float exact = 0.0f;
};

struct DecodeScratch {
    std::vector<float> frames;   // of the frames others depend on, AoS [t][voxel][3]: reconstruction (details in 1.3)
    std::vector<float> rr;       // one frame's spatial residual (reconstruction in 1.3)
    std::vector<float> details;  // one frame's details (1.3)
    std::vector<std::uint8_t> raw;
    std::vector<SpecialValue> specials;                 // of the frame being decoded
    std::vector<std::pair<std::size_t, float>> exacts;  // (float index in the frame, value)
};
thread_local DecodeScratch decode_scratch;

/// Makes `v` hold at least n elements. Never shrinks: units differ in size, and growing back
/// after a shrink would zero-fill the tail on every larger unit (2 % of a decode_frame).
template <class T>
void reserve_scratch(std::vector<T>& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
}

/// Where a frame's side values come from: its own streams (framed units) or the unit's
/// shared ones (single-stream units, read in step with the codes).
struct SideStreams {
    ByteReader varints;
    const std::uint8_t* exacts;
    std::size_t exact_count, exact_index = 0;
};

/// Reads the side values of a frame's special codes from `side`, in code order, into
/// `specials` (bins checked within the encoder's range, exact values finite).
void read_specials(const std::int8_t* ci, std::size_t n, SideStreams& side, std::vector<SpecialValue>& specials) {
    specials.clear();
    for (std::size_t i = 0; i < n; ++i) {
        if (i + 8 <= n) {  // eight codes at a time: a special byte is 0x80 or 0x81
            std::uint64_t w;
            std::memcpy(&w, ci + i, 8);
            const std::uint64_t x = (w & 0xfefefefefefefefeull) ^ 0x8080808080808080ull;
            if (((x - 0x0101010101010101ull) & ~x & 0x8080808080808080ull) == 0) {  // no zero byte
                i += 7;
                continue;
            }
        }
        if (ci[i] > code_exact) continue;
        SpecialValue v;
        v.index = i;
        v.is_bin = ci[i] == code_varint;
        if (v.is_bin) {
            v.bin = unzigzag(side.varints.varint());
            if (v.bin <= -std::int64_t(varint_limit) || v.bin >= std::int64_t(varint_limit))
                side.varints.fail("pred unit's bin index " + std::to_string(v.bin) + " is out of range");
        } else {
            if (side.exact_index >= side.exact_count) side.varints.fail("pred unit's exact stream ends early");
            std::memcpy(&v.exact, side.exacts + 4 * side.exact_index++, 4);
            if (!std::isfinite(v.exact)) side.varints.fail("pred unit's exact value is not finite");
        }
        specials.push_back(v);
    }
}

/// Refuses flags (read from the unit, so untrusted) that predict in time a frame with no frame
/// to be predicted from: the group's first frame (its low neighbour is -1). Every other frame
/// has a low neighbour, coded before it; a nonzero flag means "predicted in time".
void check_time_flags(const TimeOrder& to, const std::uint8_t* flags, const ByteReader& errors) {
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        if (flags[t] && to.lo[t] < 0) errors.fail("pred unit predicts its first frame in time");
    }
}

/// The frames a decode needs, from the flags (which check_time_flags has accepted): every frame,
/// or `only_frame` and, transitively, the frames it is predicted from. `last` is the last one in
/// coding order.
struct NeededFrames {
    bool needed[64];
    int last;
    NeededFrames(const TimeOrder& to, const std::uint8_t* flags, int only_frame) {
        std::fill(needed, needed + 64, only_frame < 0);
        last = to.count - 1;
        if (only_frame < 0) return;
        needed[only_frame] = true;
        for (int k = to.count - 1; k >= 0; --k) {
            const int t = to.order[k];
            if (t == only_frame) last = k;
            if (!needed[t] || !flags[t]) continue;
            if (to.lo[t] >= 0) needed[to.lo[t]] = true;  // never -1 after check_time_flags; kept in range regardless
            if (to.hi[t] >= 0) needed[to.hi[t]] = true;
        }
    }
};

/// Rebuilds the frames of one unit, in coding order, from each frame's codes and side values:
/// a requested frame straight into `out`, a frame others depend on into the frame store.
class UnitRebuilder {
public:
    /// `details`: format 1.3's time prediction, of the frames' details rather than of their
    /// reconstruction.
    UnitRebuilder(const UnitShape& shape, SpaceScheme scheme, bool details, const TimeOrder& to,
                  const std::uint8_t* flags, float abs_bound, float* out, const OutLayout& layout, int only_frame,
                  DecodeScratch& s, const ByteReader& errors)
        : shape_(shape), scheme_(scheme), details_(details), to_(to), flags_(flags), twoe_(2.0f * abs_bound),
          out_(out), layout_(layout), only_frame_(only_frame), s_(s), errors_(errors), n_(3 * shape.voxels()) {
        reserve_scratch(s_.frames, shape.values() + 4);  // + 4: voxels are read four floats at a time
        reserve_scratch(s_.rr, n_ + 4);
        if (details_) reserve_scratch(s_.details, n_ + 4);
        std::fill(referenced_, referenced_ + 64, false);
        for (int k = 0; k < to.count; ++k) {
            const int t = to.order[k];
            if (!flags[t] || to.lo[t] < 0) continue;
            referenced_[to.lo[t]] = true;
            if (to.hi[t] >= 0) referenced_[to.hi[t]] = true;
        }
    }

    /// Frame t from its codes `ci` (null: all zero) and the side values of its special codes,
    /// read into the scratch's `specials` by read_specials.
    void frame(int t, const std::int8_t* ci) {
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

private:
    /// The side value of the special code `code` at `index` among the frame's codes, which
    /// read_specials must have read for it.
    const SpecialValue& special_at(std::size_t index, std::int8_t code) const {
        const auto it = std::lower_bound(s_.specials.begin(), s_.specials.end(), index,
                                         [](const SpecialValue& v, std::size_t i) { return v.index < i; });
        if (it == s_.specials.end() || it->index != index || (code == code_varint) != it->is_bin)
            errors_.fail("pred unit's side streams do not match its codes");
        return *it;
    }

    /// Format 1.3: a frame's details are its time prediction (the mean of the details of the
    /// frames it is predicted from, or a copy of one) plus its codes' bins; its reconstruction
    /// is one spatial pass over them. A frame that is not output needs no spatial pass at all.
    void detail_frame(int t, const std::int8_t* ci) {
        const bool timed = flags_[t] != 0, output = t == only_frame_ || only_frame_ < 0;
        const float* lo = timed ? &s_.frames[std::size_t(to_.lo[t]) * n_] : nullptr;
        const float* hi = timed && to_.hi[t] >= 0 ? &s_.frames[std::size_t(to_.hi[t]) * n_] : nullptr;
        float* d = referenced_[t] ? &s_.frames[std::size_t(t) * n_] : timed ? s_.details.data() : nullptr;
        if (d) {
            auto fill = [&](auto prediction) {  // one loop per kind of time prediction
                if (ci)
                    for (std::size_t j = 0; j < n_; ++j) d[j] = prediction(j) + float(ci[j]) * twoe_;
                else
                    for (std::size_t j = 0; j < n_; ++j) d[j] = prediction(j);
                for (const SpecialValue& v : s_.specials)  // an exact value's detail is its time prediction
                    d[v.index] = prediction(v.index) + (v.is_bin ? float(int(v.bin)) * twoe_ : 0.0f);
            };
            if (hi)
                fill([&](std::size_t j) { return 0.5f * (lo[j] + hi[j]); });
            else if (lo)
                fill([&](std::size_t j) { return lo[j]; });
            else
                fill([](std::size_t) { return 0.0f; });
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
    bool referenced_[64];  // frame t is some time-predicted frame's lo or hi
    static constexpr float zero_row_[3 * 64] = {};  // a residual row of the widest brick
};

}  // namespace

void pred_decode(UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what) {
    ByteReader r(payload, size, what);
    const std::size_t n = 3 * shape.voxels();
    const std::uint8_t* flags = r.take(std::size_t(shape.nt));
    const TimeOrder to(shape.nt);
    struct FrameEntry {
        std::size_t bytes, varint_bytes, exact_count, offset;
    } entries[64];
    std::size_t offset = 0;
    for (int k = 0; k < to.count; ++k) {
        FrameEntry& e = entries[k];
        e.bytes = std::size_t(r.varint());
        e.varint_bytes = std::size_t(r.varint());
        e.exact_count = std::size_t(r.varint());
        if (e.varint_bytes > n * 10 || e.exact_count > n) r.fail("pred frame's side streams larger than its brick");
        if (e.bytes > size) r.fail("pred frame's stream larger than its unit");
        e.offset = offset;
        offset += e.bytes;
    }
    if (offset != r.remaining()) r.fail("pred frame streams do not fill the unit");
    const std::uint8_t* streams = r.take(offset);
    check_time_flags(to, flags, r);
    const NeededFrames need(to, flags, only_frame);
    DecodeScratch& s = decode_scratch;
    const SpaceScheme scheme = mode == UnitMode::coded_frames ? SpaceScheme::faces_zyx : SpaceScheme::faces_xyz;
    UnitRebuilder rebuild(shape, scheme, mode == UnitMode::detail_frames_xyz, to, flags, abs_bound, out, layout,
                          only_frame, s, r);
    for (int k = 0; k <= need.last; ++k) {
        const int t = to.order[k];
        if (!need.needed[t]) continue;  // its stream is never read
        const FrameEntry& e = entries[k];
        if (e.bytes == 0) {  // all codes zero
            if (e.varint_bytes + e.exact_count > 0) r.fail("pred frame " + std::to_string(t) + " has side values but no codes");
            s.specials.clear();
            rebuild.frame(t, nullptr);
            continue;
        }
        const std::size_t raw_size = n + e.varint_bytes + 4 * e.exact_count;
        reserve_scratch(s.raw, raw_size + 4);  // + 4: codes are read four at a time
        const std::size_t got = ZSTD_decompressDCtx(zstd.framed_d, s.raw.data(), raw_size, streams + e.offset, e.bytes);
        if (ZSTD_isError(got) || got != raw_size) r.fail("pred frame " + std::to_string(t) + "'s stream is corrupt");
        SideStreams side{ByteReader(s.raw.data() + n, e.varint_bytes, what), s.raw.data() + n + e.varint_bytes,
                         e.exact_count};
        const auto* codes = reinterpret_cast<const std::int8_t*>(s.raw.data());
        // Without side values the encoder wrote no special code: the scan is skipped (and a forged
        // one decodes as the bin it spells).
        if (e.varint_bytes + e.exact_count > 0)
            read_specials(codes, n, side, s.specials);
        else
            s.specials.clear();
        rebuild.frame(t, codes);
        if (side.varints.remaining() != 0 || side.exact_index != e.exact_count)
            r.fail("pred frame " + std::to_string(t) + "'s side streams do not match its codes");
    }
}

void pred_decode_single_stream(const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                               float abs_bound, float* out, const OutLayout& layout, int only_frame,
                               const char* what) {
    ByteReader r(payload, size, what);
    const std::size_t n = 3 * shape.voxels(), values = shape.values();
    const std::uint64_t varint_bytes = r.varint(), exact_count = r.varint();
    if (varint_bytes > values * 10 || exact_count > values) r.fail("pred unit side streams larger than its brick");
    const std::size_t raw_size = std::size_t(shape.nt) + values + std::size_t(varint_bytes) + std::size_t(exact_count) * 4;
    DecodeScratch& s = decode_scratch;
    reserve_scratch(s.raw, raw_size + 4);  // + 4: codes are read four at a time
    ZstdPrefix raw(zstd.d, payload + (size - r.remaining()), r.remaining(), s.raw.data(), raw_size, r);
    raw.ensure(std::size_t(shape.nt));
    const std::uint8_t* flags = s.raw.data();
    const auto* codes = reinterpret_cast<const std::int8_t*>(flags + shape.nt);
    SideStreams side{ByteReader(flags + shape.nt + values, std::size_t(varint_bytes), what),
                     flags + shape.nt + values + varint_bytes, std::size_t(exact_count)};
    const TimeOrder to(shape.nt);
    check_time_flags(to, flags, r);
    const NeededFrames need(to, flags, only_frame);
    // One frame needs the codes up to its own (in coding order) and nothing of the side streams
    // stored after all codes, when there are none; otherwise the whole stream.
    if (only_frame >= 0 && varint_bytes == 0 && exact_count == 0)
        raw.ensure(std::size_t(shape.nt) + std::size_t(need.last + 1) * n);
    else
        raw.finish();
    UnitRebuilder rebuild(shape, SpaceScheme::plain_zyx, false, to, flags, abs_bound, out, layout, only_frame, s, r);
    for (int k = 0; k <= need.last; ++k) {
        const int t = to.order[k];
        const std::int8_t* ci = codes + std::size_t(k) * n;  // codes are in visiting order
        // Every frame's side values are read, a skipped one's too: the streams are shared.
        if (varint_bytes + exact_count > 0)
            read_specials(ci, n, side, s.specials);
        else
            s.specials.clear();
        if (need.needed[t]) rebuild.frame(t, ci);
    }
}

}  // namespace loopfield::detail
