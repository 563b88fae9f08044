// `pred`: error-bounded prediction coding of one unit, in the manner of SZ3.
//
// The unit's frames are visited in a dyadic order (0, then the odd multiples of each power
// of two, coarse to fine). Each frame is coded by a dyadic scheme in 3D (along x, then y, then z, at each
// level; format 1.1's z, y, x order measured 8-14 % larger on the demo plume and the
// turbulent field), with the brick's far faces coded first so that every point has known
// neighbours on both sides: cubic interpolation inside, Lagrange through the nearest
// known points next to the faces (format 1.0's scheme copied the left neighbour at
// the far faces; at 16^3 bricks that cost 10 % of the ratio on turbulent fields).
// A value's detail is its difference from that spatial prediction. Time prediction (format 1.3)
// is of the details: a frame's are predicted by the linear interpolation of those of its two
// neighbours at distance s coded before it (or a copy of the earlier one at the group's end).
// Space and time are linear, so this predicts as well as interpolating the reconstructed
// frames (format 1.2) did, but a frame that others are predicted from needs no spatial pass
// when only they are decoded: decode_frame 1.3x faster on the demo plume, 1.1x on the
// turbulent field. Each detail is quantised to a bin of width 2e around its prediction, so every
// component is within e of the original; a value whose bin index is large goes to
// a varint side stream, one that float rounding would push past e is stored exactly.
// The bound is on the vector, |error| <= sqrt(3) e, so the encoder quantises the
// three components of a voxel together: among the nearest bins and the bins one step
// nearer zero it picks the cheapest choice whose vector error is within the bound
// (often all zero where per-component rounding would not be). The decoder does not
// need to know. Per frame the encoder keeps time prediction only when it saves enough bits
// for the frames it adds to a one-frame decode.
//
// Each frame's codes and side values are one zstd frame of their own (without the magic number),
// so decoding one frame reads only the frames it was predicted from (at most
// log2(frames_per_group) + 1), which keeps decode_frame cheap. Per-frame entropy tables cost
// little (1-5 % of the ratio on the demo plume; on the turbulent field they gain 1 %, since
// intra-coded and time-predicted frames have different statistics).
//
// Payload (unit modes detail_frames_xyz, 1.3, coded_frames_xyz, 1.2, and coded_frames, 1.1): [nt flag bytes], then per frame in coding order
// varint stream bytes, varint varint_bytes, varint exact_count; then the frames' streams in coding
// order, each decompressing to [codes, 1 byte per value, components of a voxel together][varints]
// [exact float32s]; a frame whose codes are all zero has no stream (its three sizes are 0).
// Format 1.0's units (mode coded) hold one zstd frame for the whole unit,
// [nt flag bytes][all codes][varints][exacts] after two varints; pred_decode_single_stream reads
// them, stopping after the zstd blocks it needs (the block-by-block API, exported by the shared
// library since zstd 1.0).
#define ZSTD_STATIC_LINKING_ONLY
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
#include "unit_codec.hpp"

namespace loopfield::detail {

namespace {

constexpr int code_min = -126, code_max = 127;
constexpr std::int8_t code_varint = -128;      // bin index in the varint stream
constexpr std::int8_t code_exact = -127;       // value in the exact stream
constexpr double varint_limit = 1073741824.0;  // 2^30
constexpr double time_saving_per_added_frame = 0.1;  // see pred_encode

struct V3 {
    float c[3];
};

inline int top_stride(int n) {
    int s = 1;
    while (s * 2 < n) s *= 2;
    return s;
}

/// How a position on one axis is predicted from positions known before its level: a copy of
/// one, the mean of those at -s and +s, the cubic through -3s, -s, +s, +3s, or (next to the far
/// face, in the faces scheme) the Lagrange polynomial through the 2 to 4 nearest known ones.
enum class Kind : std::uint8_t { copy, linear, cubic, general };
struct Tap {
    int pos = 0, s = 1;  // position on the axis, stride of its level
    Kind kind = Kind::copy;
    int taps = 0;               // general: how many neighbours
    int off[4] = {0, 0, 0, 0};  // copy: off[0]; general: neighbour positions - pos
    float w[4] = {0, 0, 0, 0};  // general: their weights, summed in this order
};

/// The coding order along one axis of n voxels, level by level. Level 0 holds the far face
/// (position n - 1, a copy of 0) in the faces scheme and nothing in the plain one; level
/// l >= 1 has stride s = top >> (l - 1) and codes the odd multiples of s (below n - 1 with
/// faces). Plain is format 1.0's scheme, whose far positions are copies of their left
/// neighbour; with faces known from the start, every position has a neighbour on each side.
class AxisPlan {
public:
    AxisPlan(int n, int top, bool faces) {
        const auto known = [&](int s) {  // positions known once the level of stride s is coded
            std::vector<int> k;
            for (int p = 0; p < n; ++p)
                if (p % s == 0 || (faces && p == n - 1)) k.push_back(p);
            return k;
        };
        std::vector<Tap> face;
        if (faces && n > 1) {
            Tap t;
            t.pos = n - 1;
            t.off[0] = -(n - 1);
            face.push_back(t);
        }
        coded_.push_back(face);
        before_.push_back({0});
        after_.push_back(known(n));  // 0, and the far face
        for (int s = top; s >= 1; s /= 2) {
            std::vector<Tap> taps;
            for (int i = s; i < (faces ? n - 1 : n); i += 2 * s) taps.push_back(faces ? faces_tap(i, s, n) : plain_tap(i, s, n));
            coded_.push_back(taps);
            before_.push_back(known(2 * s));
            after_.push_back(known(s));
        }
        for (const std::vector<Tap>& taps : coded_) {  // runs of one evenly spaced kind; general taps alone
            std::vector<Run> runs;
            for (std::size_t k = 0; k < taps.size(); ++k) {
                const bool joins = !runs.empty() && taps[k].kind != Kind::general &&
                                   taps[k].kind == taps[runs.back().first].kind &&
                                   taps[k].off[0] == taps[runs.back().first].off[0];
                if (joins)
                    ++runs.back().count;
                else
                    runs.push_back({k, 1});
            }
            runs_.push_back(runs);
        }
        for (std::size_t l = 0; l < before_.size(); ++l) {  // leading multiples of the level's 2s (before), s (after)
            const int s = l == 0 ? n : top >> (l - 1);
            uniform_before_.push_back(leading_multiples(before_[l], l == 0 ? n : 2 * s));
            uniform_after_.push_back(leading_multiples(after_[l], s));
        }
    }
    int levels() const { return int(coded_.size()); }
    const std::vector<Tap>& coded(int l) const { return coded_[std::size_t(l)]; }
    /// The taps of level l as runs of one evenly spaced kind (2s apart), each general tap alone.
    struct Run {
        std::size_t first;
        int count;
    };
    const std::vector<Run>& runs(int l) const { return runs_[std::size_t(l)]; }
    /// Positions known before level l (where the other axes' passes of level l run).
    const std::vector<int>& known_before(int l) const { return before_[std::size_t(l)]; }
    /// How many of those are 0, 2s, 4s, ... (evenly spaced, then the far face if it is not).
    int uniform_before(int l) const { return uniform_before_[std::size_t(l)]; }
    /// Positions known once level l is coded, and how many of them are 0, s, 2s, ...
    const std::vector<int>& known_after(int l) const { return after_[std::size_t(l)]; }
    int uniform_after(int l) const { return uniform_after_[std::size_t(l)]; }

private:
    static int leading_multiples(const std::vector<int>& positions, int stride) {
        int u = 0;
        while (u < int(positions.size()) && positions[std::size_t(u)] == u * stride) ++u;
        return u;
    }
    static Tap plain_tap(int i, int s, int n) {
        Tap t;
        t.pos = i, t.s = s;
        t.kind = i + s >= n ? Kind::copy : i >= 3 * s && i + 3 * s < n ? Kind::cubic : Kind::linear;
        t.off[0] = -s;
        return t;
    }
    static Tap faces_tap(int i, int s, int n) {
        int pts[4], c = 0;
        if (i >= 3 * s) pts[c++] = i - 3 * s;
        pts[c++] = i - s;
        const int r1 = std::min(i + s, n - 1);
        pts[c++] = r1;
        if (r1 < n - 1) pts[c++] = std::min(r1 + 2 * s, n - 1);
        Tap t;
        t.pos = i, t.s = s;
        if (c == 4 && pts[3] == i + 3 * s && pts[0] == i - 3 * s) {
            t.kind = Kind::cubic;
        } else if (c == 2 && pts[1] == i + s) {
            t.kind = Kind::linear;
        } else {
            t.kind = Kind::general;
            t.taps = c;
            for (int j = 0; j < c; ++j) {
                double w = 1.0;
                for (int k = 0; k < c; ++k)
                    if (k != j) w *= double(i - pts[k]) / double(pts[j] - pts[k]);
                t.off[j] = pts[j] - i;
                t.w[j] = float(w);
            }
        }
        return t;
    }
    std::vector<std::vector<Tap>> coded_;
    std::vector<std::vector<Run>> runs_;
    std::vector<std::vector<int>> before_, after_;
    std::vector<int> uniform_before_, uniform_after_;
};

/// The three axes of a brick in one scheme, built once per thread and shape.
struct SpacePlan {
    const AxisPlan &x, &y, &z;
};
inline const AxisPlan& axis_plan(int n, int top, bool faces) {
    thread_local std::unique_ptr<AxisPlan> plans[2][7][65];  // faces, log2(top), n (bricks are at most 64)
    int lt = 0;
    while ((1 << lt) < top) ++lt;
    std::unique_ptr<AxisPlan>& p = plans[faces ? 1 : 0][lt][n];
    if (!p) p = std::make_unique<AxisPlan>(n, top, faces);
    return *p;
}
inline SpacePlan space_plan(int nx, int ny, int nz, bool faces) {
    const int top = top_stride(std::max({nx, ny, nz}));
    return {axis_plan(nx, top, faces), axis_plan(ny, top, faces), axis_plan(nz, top, faces)};
}

/// The prediction of one value at a from its neighbours `unit` floats apart per position.
template <Kind K>
inline float predict_one(const float* a, std::ptrdiff_t unit, const Tap& t) {
    const std::ptrdiff_t step = std::ptrdiff_t(t.s) * unit;
    if constexpr (K == Kind::cubic) {
        return (-a[-3 * step] + 9.0f * a[-step] + 9.0f * a[step] - a[3 * step]) * 0.0625f;
    } else if constexpr (K == Kind::linear) {
        return 0.5f * (a[-step] + a[step]);
    } else if constexpr (K == Kind::copy) {
        return a[t.off[0] * unit];
    } else {
        float v = t.w[0] * a[t.off[0] * unit];
        for (int j = 1; j < t.taps; ++j) v += t.w[j] * a[t.off[j] * unit];
        return v;
    }
}

/// The prediction of the vector at a (AoS, 3 floats per voxel).
inline V3 interpolate(const float* a, std::ptrdiff_t unit, const Tap& t) {
    V3 p;
    for (int c = 0; c < 3; ++c) switch (t.kind) {
            case Kind::cubic: p.c[c] = predict_one<Kind::cubic>(a + c, unit, t); break;
            case Kind::linear: p.c[c] = predict_one<Kind::linear>(a + c, unit, t); break;
            case Kind::copy: p.c[c] = predict_one<Kind::copy>(a + c, unit, t); break;
            case Kind::general: p.c[c] = predict_one<Kind::general>(a + c, unit, t); break;
        }
    return p;
}

/// Visits every voxel of an nx x ny x nz AoS array once, coarse to fine, in the faces scheme,
/// with the spatial prediction from voxels visited before: visit(voxel index, prediction). Per
/// level: points coded on x (at the known y, z), then on y, then on z (format 1.2's order).
template <class Visit>
inline void traverse_space(float* a, int nx, int ny, int nz, Visit&& visit) {
    const SpacePlan plan = space_plan(nx, ny, nz, true);
    visit(std::size_t(0), V3{{0.0f, 0.0f, 0.0f}});
    const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * ny;
    for (int l = 0; l < plan.x.levels(); ++l) {
        for (const int z : plan.z.known_before(l))
            for (const int y : plan.y.known_before(l))
                for (const Tap& tx : plan.x.coded(l)) {
                    const std::size_t i = std::size_t(tx.pos + y * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3, tx));
                }
        for (const int z : plan.z.known_before(l))
            for (const Tap& ty : plan.y.coded(l))
                for (const int x : plan.x.known_after(l)) {
                    const std::size_t i = std::size_t(x + ty.pos * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3 * sy, ty));
                }
        for (const Tap& tz : plan.z.coded(l))
            for (const int y : plan.y.known_after(l))
                for (const int x : plan.x.known_after(l)) {
                    const std::size_t i = std::size_t(x + y * sy + tz.pos * sz);
                    visit(i, interpolate(a + 3 * i, 3 * sz, tz));
                }
    }
}

/// Voxels of a brick (faces scheme) visited before the finest level.
inline std::size_t coarse_voxels(const UnitShape& u) {
    const SpacePlan p = space_plan(u.nx, u.ny, u.nz, true);
    const int last = p.x.levels() - 1;
    return p.x.known_before(last).size() * p.y.known_before(last).size() * p.z.known_before(last).size();
}

/// Frames in coding order; lo/hi are the frames a frame is predicted from (-1: none).
struct TimeOrder {
    int order[64];
    int lo[64], hi[64];
    int count = 0;
    explicit TimeOrder(int nt) {
        order[count++] = 0;
        lo[0] = hi[0] = -1;
        for (int s = top_stride(nt); s >= 1 && nt > 1; s /= 2)
            for (int t = s; t < nt; t += 2 * s) {
                order[count++] = t;
                lo[t] = t - s;
                hi[t] = t + s < nt ? t + s : -1;
            }
    }
};

/// The time prediction of frame t (AoS frames of n floats each).
void predict_time(const TimeOrder& to, const float* frames, std::size_t n, int t, float* pt) {
    const float* a = frames + std::size_t(to.lo[t]) * n;
    if (to.hi[t] < 0) {
        std::copy(a, a + n, pt);
        return;
    }
    const float* b = frames + std::size_t(to.hi[t]) * n;
    for (std::size_t i = 0; i < n; ++i) pt[i] = 0.5f * (a[i] + b[i]);
}

struct Streams {
    std::vector<std::int8_t> codes;
    std::vector<std::uint8_t> varints;
    std::vector<float> exacts;
    void clear() {
        codes.clear();
        varints.clear();
        exacts.clear();
    }
};

inline double code_cost(double q) { return q == 0.0 ? 0.0 : 1.0 + std::log2(std::fabs(q)); }

/// Codes one frame (AoS): v original, pt the time prediction of its details (null: none).
/// Each value's detail is pt plus its bin, its reconstruction the spatial prediction plus the
/// detail (an exact value's detail is pt). Writes both; returns a cost estimate in bits.
double code_frame(const float* v, const float* pt, float* recon, float* details, int nx, int ny, int nz, float bound,
                  Streams& out) {
    const float twoe = 2.0f * bound;
    const double inv = twoe > 0.0f ? 1.0 / double(twoe) : 0.0;
    // A hair inside sqrt(3) e, so that the encoder's verification (a square root in double) never disagrees.
    const double vector_bound_sq = 3.0 * double(bound) * double(bound) * (1.0 - 1e-9);
    double cost = 0.0;
    ByteWriter varint_writer(out.varints);
    traverse_space(recon, nx, ny, nz, [&](std::size_t i, const V3& pred) {
        const float* vi = v + 3 * i;
        const float base[3] = {pt ? pt[3 * i] : 0.0f, pt ? pt[3 * i + 1] : 0.0f, pt ? pt[3 * i + 2] : 0.0f};
        // Nearest bins; each is within e of the original unless float rounding or range says otherwise.
        double q[3];
        bool representable = twoe > 0.0f;
        for (int c = 0; c < 3; ++c) {
            q[c] = std::nearbyint((double(vi[c] - base[c]) - double(pred.c[c])) * inv);
            representable = representable && std::fabs(q[c]) < varint_limit;
        }
        auto error_sq = [&](const double* qq, float* f) {
            double sum = 0.0;
            for (int c = 0; c < 3; ++c) {
                f[c] = pred.c[c] + (base[c] + float(int(qq[c])) * twoe);
                const double d = double(f[c]) - double(vi[c]);
                sum += d * d;
            }
            return sum;
        };
        float f[3];
        double best_q[3] = {q[0], q[1], q[2]};
        bool ok = representable && error_sq(q, f) <= vector_bound_sq;
        if (representable) {
            // Cheaper choices: each component at its nearest bin or one bin nearer zero (two
            // bins nearer are always beyond the bound: at least 3e away).
            double best_cost = ok ? code_cost(q[0]) + code_cost(q[1]) + code_cost(q[2]) : 1e300;
            for (int m = 1; m < 8; ++m) {
                double t[3];
                bool differs = true;
                for (int c = 0; c < 3; ++c) {
                    t[c] = q[c];
                    if ((m >> c) & 1) {
                        if (q[c] == 0.0) differs = false;
                        t[c] -= q[c] > 0 ? 1.0 : -1.0;
                    }
                }
                if (!differs) continue;
                const double tc = code_cost(t[0]) + code_cost(t[1]) + code_cost(t[2]);
                if (tc >= best_cost) continue;
                float tf[3];
                if (error_sq(t, tf) <= vector_bound_sq) {
                    best_cost = tc;
                    std::copy(t, t + 3, best_q);
                    ok = true;
                }
            }
        }
        if (ok) {
            error_sq(best_q, f);
            for (int c = 0; c < 3; ++c) {
                const int qi = int(best_q[c]);
                details[3 * i + c] = base[c] + float(qi) * twoe;
                recon[3 * i + c] = f[c];
                if (qi >= code_min && qi <= code_max) {
                    out.codes.push_back(std::int8_t(qi));
                    cost += code_cost(qi) * 1.5;
                } else {
                    out.codes.push_back(code_varint);
                    varint_writer.varint(zigzag(qi));
                    cost += 16.0;
                }
            }
            return;
        }
        for (int c = 0; c < 3; ++c) {  // stored exactly
            out.codes.push_back(code_exact);
            out.exacts.push_back(vi[c]);
            recon[3 * i + c] = vi[c];
            details[3 * i + c] = base[c];
            cost += 40.0;
        }
    });
    return cost;
}

/// Scratch reused by one thread (no allocation in steady state).
struct Scratch {
    std::vector<float> details;  // AoS [t][voxel][3]
    std::vector<float> pt, recon, details_try;
    std::vector<std::uint8_t> raw, streams, header;
    Streams with_time, without_time;
};
thread_local Scratch scratch;

struct ZstdContexts {
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZSTD_DCtx* d = ZSTD_createDCtx();         // single-stream units (format 1.0)
    ZSTD_DCtx* framed_d = ZSTD_createDCtx();  // frame streams: zstd frames without magic number
    ZstdContexts() { ZSTD_DCtx_setParameter(framed_d, ZSTD_d_format, ZSTD_f_zstd1_magicless); }
    ZstdContexts(const ZstdContexts&) = delete;
    ZstdContexts& operator=(const ZstdContexts&) = delete;
    ~ZstdContexts() {
        ZSTD_freeCCtx(c);
        ZSTD_freeDCtx(d);
        ZSTD_freeDCtx(framed_d);
    }
};
thread_local ZstdContexts zstd;

/// Whether coding codes[0, coarse) and the rest with entropy tables of their own saves more
/// than a second table costs, by their order-0 entropies (the split pays on busy frames, its
/// extra table costs on quiet ones; compressing both ways would double the encoding time).
bool split_pays(const std::vector<std::int8_t>& codes, std::size_t coarse) {
    std::uint32_t parts[2][256] = {};
    for (std::size_t i = 0; i < codes.size(); ++i) ++parts[i < coarse ? 0 : 1][std::uint8_t(codes[i])];
    auto bits = [](const std::uint32_t* h, double n) {
        double b = 0.0;
        for (int v = 0; v < 256; ++v)
            if (h[v]) b -= double(h[v]) * std::log2(double(h[v]) / n);
        return b;
    };
    std::uint32_t whole[256];
    for (int v = 0; v < 256; ++v) whole[v] = parts[0][v] + parts[1][v];
    const double n0 = double(std::min(coarse, codes.size())), n1 = double(codes.size()) - n0;
    if (n0 == 0.0 || n1 == 0.0) return false;
    constexpr double table_bits = 8.0 * 64.0;  // a Huffman table and a block header, about
    return bits(whole, n0 + n1) - bits(parts[0], n0) - bits(parts[1], n1) > table_bits;
}

/// Appends `raw` to `out` as one zstd frame with the parameters set on zstd.c, ending a block
/// after its first `split` bytes (0: no split). Returns the bytes appended.
std::size_t compress_frame(const std::vector<std::uint8_t>& raw, std::size_t split, std::vector<std::uint8_t>& out) {
    const std::size_t start = out.size(), bound = ZSTD_compressBound(raw.size()) + 64;
    out.resize(start + bound);
    ZSTD_outBuffer zo{out.data() + start, bound, 0};
    ZSTD_inBuffer zi{raw.data(), 0, 0};
    ZSTD_CCtx_reset(zstd.c, ZSTD_reset_session_only);
    ZSTD_CCtx_setPledgedSrcSize(zstd.c, raw.size());  // parameters tuned to the size, as in one call
    for (const std::size_t end : {split, raw.size()}) {
        if (end == 0) continue;
        zi.size = end;
        const ZSTD_EndDirective mode = end == raw.size() ? ZSTD_e_end : ZSTD_e_flush;
        std::size_t left;
        do {
            left = ZSTD_compressStream2(zstd.c, &zo, &zi, mode);
            if (ZSTD_isError(left)) throw Error(std::string("codec pred: zstd failed: ") + ZSTD_getErrorName(left));
            if (left > 0 && zo.pos == zo.size) throw Error("codec pred: zstd output larger than its bound");
        } while (left > 0);
    }
    out.resize(start + zo.pos);
    return zo.pos;
}

/// Appends `raw` to `out` as one zstd frame (parameters of zstd.c) made from sequences of our own:
/// runs of more than `min_run` zero bytes are copies of the zero before them (offset 1), all else
/// literals; a block ends after the first `split` bytes (0: one block). Returns the number of
/// sequences, which is what zstd's decoding time follows.
std::size_t compress_runs(const std::vector<std::uint8_t>& raw, std::size_t split, std::size_t min_run,
                          std::vector<std::uint8_t>& out) {
    thread_local std::vector<ZSTD_Sequence> sequences;
    sequences.clear();
    auto block = [&](std::size_t begin, std::size_t end) {
        unsigned literals = 0;
        for (std::size_t p = begin; p < end;) {
            std::size_t run = p;
            while (run < end && raw[run] == 0) ++run;
            if (run - p > min_run) {  // one zero literal, then the copy of it
                sequences.push_back({1, literals + 1, unsigned(run - p - 1), 0});
                literals = 0;
                p = run;
            } else {
                literals += unsigned(std::max<std::size_t>(run - p, 1));
                p = std::max(run, p + 1);
            }
        }
        sequences.push_back({0, literals, 0, 0});  // the block's last literals, ending it
    };
    if (split > 0 && split < raw.size()) {
        block(0, split);
        block(split, raw.size());
    } else {
        block(0, raw.size());
    }
    const std::size_t start = out.size(), bound = ZSTD_compressBound(raw.size()) + 64;
    out.resize(start + bound);
    ZSTD_CCtx_reset(zstd.c, ZSTD_reset_session_only);
    const std::size_t n = ZSTD_compressSequences(zstd.c, out.data() + start, bound, sequences.data(), sequences.size(),
                                                 raw.data(), raw.size());
    if (ZSTD_isError(n)) throw Error(std::string("codec pred: zstd failed: ") + ZSTD_getErrorName(n));
    out.resize(start + n);
    return sequences.size();
}

/// The sequences of a zstd frame (magicless, as zstd.c writes it), from its block and section
/// headers (RFC 8878), plus one per block, as compress_runs counts them.
std::size_t count_sequences(const std::uint8_t* p, std::size_t size) {
    std::size_t i = 0;
    const std::uint8_t descriptor = p[i++];
    const int content_size_flag = descriptor >> 6, single_segment = (descriptor >> 5) & 1;
    constexpr std::size_t dictionary_id_bytes[] = {0, 1, 2, 4}, content_size_bytes[] = {0, 2, 4, 8};
    i += single_segment ? 0 : 1;  // window descriptor
    i += dictionary_id_bytes[descriptor & 3];
    i += content_size_flag == 0 ? std::size_t(single_segment) : content_size_bytes[content_size_flag];
    std::size_t sequences = 0;
    for (bool last = false; !last && i + 3 <= size;) {
        const std::uint32_t header = std::uint32_t(p[i]) | std::uint32_t(p[i + 1]) << 8 | std::uint32_t(p[i + 2]) << 16;
        i += 3;
        last = header & 1;
        const int type = (header >> 1) & 3;  // 0 raw, 1 RLE, 2 compressed
        const std::size_t block_size = header >> 3;
        ++sequences;
        if (type == 2) {
            const std::uint8_t* b = p + i;
            const int literals_type = b[0] & 3, size_format = (b[0] >> 2) & 3;
            std::size_t j;
            if (literals_type <= 1) {  // raw or RLE literals
                const std::size_t h = size_format == 1 ? 2 : size_format == 3 ? 3 : 1;
                const std::size_t regenerated = h == 1 ? std::size_t(b[0] >> 3)
                                                : h == 2 ? std::size_t(b[0] >> 4) + (std::size_t(b[1]) << 4)
                                                         : std::size_t(b[0] >> 4) + (std::size_t(b[1]) << 4) + (std::size_t(b[2]) << 12);
                j = h + (literals_type == 0 ? regenerated : 1);
            } else {  // Huffman-coded literals: regenerated then compressed size after the 4 type bits
                const std::size_t h = size_format <= 1 ? 3 : size_format == 2 ? 4 : 5;
                const int bits = size_format <= 1 ? 10 : size_format == 2 ? 14 : 18;
                std::uint64_t v = 0;
                for (std::size_t k = 0; k < h; ++k) v |= std::uint64_t(b[k]) << (8 * k);
                j = h + std::size_t((v >> (4 + bits)) & ((std::uint64_t(1) << bits) - 1));
            }
            const std::uint8_t s0 = b[j];
            sequences += s0 < 128 ? s0 : s0 < 255 ? (std::size_t(s0 - 128) << 8) + b[j + 1] : b[j + 1] + (std::size_t(b[j + 2]) << 8) + 0x7F00;
        }
        i += type == 1 ? 1 : block_size;
    }
    return sequences;
}

/// Appends a frame's bytes `raw` to `out` as one zstd frame, the best of several codings of
/// the same bytes; returns the bytes appended. `coarse`: bytes of the coarse levels' codes.
///
/// zstd's own parse, in one block or (`split_parse`) a block ending after the coarse codes so that
/// the fine level (7/8 of the codes, mostly small) gets entropy tables of its own. Then the
/// same bytes from sequences of our own, zero runs as the only matches, with and without the
/// split: often smaller than zstd's parse (its many short matches cost more than they save),
/// always fewer sequences, so faster to decode. Kept: the stream of fewest bytes plus sequences,
/// so each sequence has to save a byte. zstd's decoding time follows its sequences, and on busy
/// frames its parse finds many short matches (chance repeats of small codes) that save less:
/// there, literals alone decode 1.6x faster for 11 % more bytes. Against keeping the smallest
/// stream, at 0.5 %: turbulent field 3.7 % larger, decode_frame 1.05 -> 0.83 ms; plume 1 % larger.
std::size_t compress_frame_stream(const std::vector<std::uint8_t>& raw, std::size_t coarse, bool split_parse,
                                  std::vector<std::uint8_t>& out) {
    const std::size_t start = out.size();
    const std::size_t parsed = compress_frame(raw, split_parse ? coarse : 0, out);
    if (raw.size() > ZSTD_BLOCKSIZE_MAX) return parsed;  // our blocks must fit zstd's
    constexpr std::size_t literals_only = std::size_t(-1);
    constexpr std::size_t runs[] = {8, 16, literals_only};
    const std::size_t splits[] = {0, coarse};
    struct Candidate {
        std::vector<std::uint8_t> bytes;
        std::size_t sequences = 0;
    };
    thread_local Candidate candidates[std::size(splits) * std::size(runs)];
    std::size_t k = 0;
    for (const std::size_t split : splits)
        for (const std::size_t run : runs) {
            Candidate& c = candidates[k++];
            c.bytes.clear();
            c.sequences = compress_runs(raw, split, run, c.bytes);
        }
    auto cost = [](std::size_t bytes, std::size_t sequences) { return bytes + sequences; };  // a byte per sequence
    const Candidate* best = nullptr;
    std::size_t best_cost = cost(parsed, count_sequences(out.data() + start, parsed));
    for (const Candidate& c : candidates)
        if (cost(c.bytes.size(), c.sequences) < best_cost) best = &c, best_cost = cost(c.bytes.size(), c.sequences);
    if (!best) return parsed;
    out.resize(start);
    out.insert(out.end(), best->bytes.begin(), best->bytes.end());
    return best->bytes.size();
}

}  // namespace

void pred_encode(const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                 std::vector<std::uint8_t>& out) {
    const std::size_t n = 3 * shape.voxels();  // floats per frame
    Scratch& s = scratch;
    s.details.assign(shape.values(), 0.0f);
    s.pt.resize(n);
    s.recon.resize(n);
    s.details_try.resize(n);
    const TimeOrder to(shape.nt);
    std::vector<std::uint8_t> flags(std::size_t(shape.nt), 0);
    ZSTD_CCtx_reset(zstd.c, ZSTD_reset_session_and_parameters);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_compressionLevel, zstd_level);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_format, ZSTD_f_zstd1_magicless);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_contentSizeFlag, 0);  // the header records the sizes
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_checksumFlag, 0);     // the asset checksums every unit
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_dictIDFlag, 0);
    // Matches of 6 bytes or more only: on busy bricks the shorter ones cost the decoder more time
    // than they save bytes (turbulent field at 0.5 %: zstd decodes 19 % faster and the unit is
    // 1.4 % smaller; the plume's quiet codes match in long runs either way).
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_minMatch, 6);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_blockDelimiters, ZSTD_sf_explicitBlockDelimiters);  // compress_runs
    s.streams.clear();
    s.header.clear();
    ByteWriter header(s.header);
    std::uint64_t path[64];  // bit f of path[t]: decoding frame t decodes frame f
    for (int t = 0; t < shape.nt; ++t) path[t] = std::uint64_t(1) << t;
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        const float* v = in + std::size_t(t) * n;
        float* details = &s.details[std::size_t(t) * n];
        s.without_time.clear();
        const double cost_plain =
            code_frame(v, nullptr, s.recon.data(), details, shape.nx, shape.ny, shape.nz, abs_bound, s.without_time);
        bool use_time = false;
        if (to.lo[t] >= 0) {
            predict_time(to, s.details.data(), n, t, s.pt.data());
            s.with_time.clear();
            const double cost_time = code_frame(v, s.pt.data(), s.recon.data(), s.details_try.data(), shape.nx,
                                                shape.ny, shape.nz, abs_bound, s.with_time);
            // decode_frame reads every frame on the prediction path: each frame a time-predicted one
            // adds to it must save a tenth of the frame's bits, or the frame is coded alone. On the
            // turbulent field this drops frame 2's 16 % saving (it would need frames 0 and 4): 1.2 %
            // larger, decode_frame 1.28 -> 1.05 ms at 0.5 %. The plume's savings are 30-99 %.
            const std::uint64_t time_path = (std::uint64_t(1) << t) | path[to.lo[t]] | (to.hi[t] >= 0 ? path[to.hi[t]] : 0);
            const double added = double(std::bitset<64>(time_path).count() - 1);
            use_time = cost_time < cost_plain * (1.0 - time_saving_per_added_frame * added);
            if (use_time) {
                path[t] = time_path;
                std::copy(s.details_try.begin(), s.details_try.end(), details);
            }
        }
        flags[std::size_t(t)] = use_time ? 1 : 0;
        // The frame's own stream: codes, varints, exacts.
        const Streams& f = use_time ? s.with_time : s.without_time;
        // A frame whose codes are all zero (its residual is zero: the frame is its time
        // prediction) has no stream at all, and its decoding skips the spatial pass.
        if (f.varints.empty() && f.exacts.empty() &&
            std::all_of(f.codes.begin(), f.codes.end(), [](std::int8_t c) { return c == 0; })) {
            header.varint(0);
            header.varint(0);
            header.varint(0);
            continue;
        }
        s.raw.clear();
        ByteWriter raw(s.raw);
        raw.bytes(f.codes.data(), f.codes.size());
        raw.bytes(f.varints.data(), f.varints.size());
        raw.bytes(f.exacts.data(), f.exacts.size() * sizeof(float));
        const std::size_t coarse = 3 * coarse_voxels(shape);
        const std::size_t size = compress_frame_stream(s.raw, coarse, split_pays(f.codes, coarse), s.streams);
        header.varint(size);
        header.varint(f.varints.size());
        header.varint(f.exacts.size());
    }
    ByteWriter w(out);
    w.bytes(flags.data(), flags.size());
    w.bytes(s.header.data(), s.header.size());
    w.bytes(s.streams.data(), s.streams.size());
}

namespace {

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
