// `pred`: error-bounded prediction coding of one unit, in the manner of SZ3.
//
// Time first: the unit's frames are visited in a dyadic order (0, then the odd
// multiples of each power of two, coarse to fine); a frame is predicted by the
// linear interpolation of its two already reconstructed neighbours at distance s
// (or a copy of the earlier one at the group's end). Then space: the residual of
// each component is coded by the same dyadic scheme in 3D (cubic interpolation
// along z, then y, then x, at each level; linear or copy at the brick's faces).
// Each residual is quantised to a bin of width 2e around its prediction, so every
// component is within e of the original; a value whose bin index is large goes to
// a varint side stream, one that float rounding would push past e is stored exactly.
// The bound is on the vector, |error| <= sqrt(3) e, so the encoder quantises the
// three components of a voxel together: among the nearest bins and the bins one step
// nearer zero it picks the cheapest choice whose vector error is within the bound
// (often all zero where per-component rounding would not be). The decoder does not
// need to know. Per frame the encoder keeps time prediction only when it pays.
// Codes, side streams and flags are compressed together by zstd.
//
// Decoding one frame touches only the frames it was predicted from (at most
// log2(frames_per_group) + 1 frames), which keeps decode_frame cheap.
//
// Payload: varint varint_bytes, varint exact_count, then one zstd frame holding
// [nt flag bytes][codes, 1 byte per value, components of a voxel together][varints][exact float32s].
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "bytes.hpp"
#include "loopfield/error.hpp"
#include "unit_codec.hpp"

namespace loopfield::detail {

namespace {

constexpr int code_min = -126, code_max = 127;
constexpr std::int8_t code_varint = -128;      // bin index in the varint stream
constexpr std::int8_t code_exact = -127;       // value in the exact stream
constexpr double varint_limit = 1073741824.0;  // 2^30

struct V3 {
    float c[3];
};

/// Prediction of the vector at a (AoS, 3 floats per voxel) from its neighbours at
/// +-step and +-3 step floats along one axis, at index i of n with stride s.
inline V3 interpolate(const float* a, std::ptrdiff_t step, int i, int s, int n) {
    V3 p;
    if (i + s < n) {
        if (i >= 3 * s && i + 3 * s < n) {
            for (int c = 0; c < 3; ++c)
                p.c[c] = (-a[c - 3 * step] + 9.0f * a[c - step] + 9.0f * a[c + step] - a[c + 3 * step]) * 0.0625f;
        } else {
            for (int c = 0; c < 3; ++c) p.c[c] = 0.5f * (a[c - step] + a[c + step]);
        }
    } else {
        for (int c = 0; c < 3; ++c) p.c[c] = a[c - step];
    }
    return p;
}

inline int top_stride(int n) {
    int s = 1;
    while (s * 2 < n) s *= 2;
    return s;
}

/// Visits every voxel of an nx x ny x nz AoS array once, coarse to fine, with the
/// spatial prediction from voxels visited before: visit(voxel index, prediction).
template <class Visit>
inline void traverse_space(float* a, int nx, int ny, int nz, Visit&& visit) {
    visit(std::size_t(0), V3{{0.0f, 0.0f, 0.0f}});
    const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * ny;
    for (int s = top_stride(std::max({nx, ny, nz})); s >= 1; s /= 2) {
        for (int z = s; z < nz; z += 2 * s)
            for (int y = 0; y < ny; y += 2 * s)
                for (int x = 0; x < nx; x += 2 * s) {
                    const std::size_t i = std::size_t(x + y * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3 * s * sz, z, s, nz));
                }
        for (int z = 0; z < nz; z += s)
            for (int y = s; y < ny; y += 2 * s)
                for (int x = 0; x < nx; x += 2 * s) {
                    const std::size_t i = std::size_t(x + y * sy + z * sz);
                    visit(i, interpolate(a + 3 * i, 3 * s * sy, y, s, ny));
                }
        for (int z = 0; z < nz; z += s)
            for (int y = 0; y < ny; y += s) {
                const std::size_t row = std::size_t(y * sy + z * sz);
                for (int x = s; x < nx; x += 2 * s)
                    visit(row + std::size_t(x), interpolate(a + 3 * (row + std::size_t(x)), 3 * s, x, s, nx));
            }
    }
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
    void append(const Streams& o) {
        codes.insert(codes.end(), o.codes.begin(), o.codes.end());
        varints.insert(varints.end(), o.varints.begin(), o.varints.end());
        exacts.insert(exacts.end(), o.exacts.begin(), o.exacts.end());
    }
};

inline double code_cost(double q) { return q == 0.0 ? 0.0 : 1.0 + std::log2(std::fabs(q)); }

/// Codes one frame (AoS): v original, pt time prediction (null: none); writes the
/// reconstruction to `recon`. Returns a cost estimate in bits.
double code_frame(const float* v, const float* pt, float* rr, float* recon, int nx, int ny, int nz, float bound,
                  Streams& out) {
    const float twoe = 2.0f * bound;
    const double inv = twoe > 0.0f ? 1.0 / double(twoe) : 0.0;
    // A hair inside sqrt(3) e, so that the encoder's verification (a square root in double) never disagrees.
    const double vector_bound_sq = 3.0 * double(bound) * double(bound) * (1.0 - 1e-9);
    double cost = 0.0;
    ByteWriter varint_writer(out.varints);
    traverse_space(rr, nx, ny, nz, [&](std::size_t i, const V3& pred) {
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
                f[c] = base[c] + (pred.c[c] + float(int(qq[c])) * twoe);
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
                rr[3 * i + c] = pred.c[c] + float(qi) * twoe;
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
            rr[3 * i + c] = vi[c] - base[c];
            cost += 40.0;
        }
    });
    return cost;
}

/// Scratch reused by one thread (no allocation in steady state).
struct Scratch {
    std::vector<float> frames;  // reconstruction, AoS [t][voxel][3]
    std::vector<float> pt, rr, recon_try;
    std::vector<std::uint8_t> raw;
    Streams with_time, without_time, all;
};
thread_local Scratch scratch;

struct ZstdContexts {
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZSTD_DCtx* d = ZSTD_createDCtx();
    ZstdContexts() = default;
    ZstdContexts(const ZstdContexts&) = delete;
    ZstdContexts& operator=(const ZstdContexts&) = delete;
    ~ZstdContexts() {
        ZSTD_freeCCtx(c);
        ZSTD_freeDCtx(d);
    }
};
thread_local ZstdContexts zstd;

}  // namespace

void pred_encode(const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                 std::vector<std::uint8_t>& out) {
    const std::size_t n = 3 * shape.voxels();  // floats per frame
    Scratch& s = scratch;
    s.frames.assign(shape.values(), 0.0f);
    s.pt.resize(n);
    s.rr.resize(n);
    s.recon_try.resize(n);
    const TimeOrder to(shape.nt);
    std::vector<std::uint8_t> flags(std::size_t(shape.nt), 0);
    s.all.clear();
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        const float* v = in + std::size_t(t) * n;
        float* recon = &s.frames[std::size_t(t) * n];
        s.without_time.clear();
        const double cost_plain =
            code_frame(v, nullptr, s.rr.data(), recon, shape.nx, shape.ny, shape.nz, abs_bound, s.without_time);
        bool use_time = false;
        if (to.lo[t] >= 0) {
            predict_time(to, s.frames.data(), n, t, s.pt.data());
            s.with_time.clear();
            const double cost_time = code_frame(v, s.pt.data(), s.rr.data(), s.recon_try.data(), shape.nx, shape.ny,
                                                shape.nz, abs_bound, s.with_time);
            use_time = cost_time < cost_plain;
            if (use_time) std::copy(s.recon_try.begin(), s.recon_try.end(), recon);
        }
        flags[std::size_t(t)] = use_time ? 1 : 0;
        s.all.append(use_time ? s.with_time : s.without_time);
    }
    // Raw stream: flags, codes, varints, exacts.
    s.raw.clear();
    ByteWriter raw(s.raw);
    raw.bytes(flags.data(), flags.size());
    raw.bytes(s.all.codes.data(), s.all.codes.size());
    raw.bytes(s.all.varints.data(), s.all.varints.size());
    raw.bytes(s.all.exacts.data(), s.all.exacts.size() * sizeof(float));

    ByteWriter w(out);
    w.varint(s.all.varints.size());
    w.varint(s.all.exacts.size());
    ZSTD_CCtx_reset(zstd.c, ZSTD_reset_session_and_parameters);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_compressionLevel, zstd_level);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_contentSizeFlag, 0);
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_checksumFlag, 0);  // the asset checksums every unit
    ZSTD_CCtx_setParameter(zstd.c, ZSTD_c_dictIDFlag, 0);
    const std::size_t start = out.size();
    out.resize(start + ZSTD_compressBound(s.raw.size()));
    const std::size_t z = ZSTD_compress2(zstd.c, out.data() + start, out.size() - start, s.raw.data(), s.raw.size());
    if (ZSTD_isError(z)) throw Error(std::string("codec pred: zstd failed: ") + ZSTD_getErrorName(z));
    out.resize(start + z);
}

void pred_decode(const std::uint8_t* payload, std::size_t size, const UnitShape& shape, float abs_bound, float* out,
                 const OutLayout& layout, int only_frame, const char* what) {
    ByteReader r(payload, size, what);
    const std::size_t n = 3 * shape.voxels(), values = shape.values();
    const std::uint64_t varint_bytes = r.varint(), exact_count = r.varint();
    if (varint_bytes > values * 10 || exact_count > values) r.fail("pred unit side streams larger than its brick");
    const std::size_t raw_size = std::size_t(shape.nt) + values + std::size_t(varint_bytes) + std::size_t(exact_count) * 4;
    Scratch& s = scratch;
    s.raw.resize(raw_size);
    const std::size_t got =
        ZSTD_decompressDCtx(zstd.d, s.raw.data(), raw_size, payload + (size - r.remaining()), r.remaining());
    if (ZSTD_isError(got) || got != raw_size) r.fail("pred unit's entropy stream is corrupt");
    const std::uint8_t* flags = s.raw.data();
    const auto* codes = reinterpret_cast<const std::int8_t*>(flags + shape.nt);
    ByteReader varints(flags + shape.nt + values, std::size_t(varint_bytes), what);
    const std::uint8_t* exacts = flags + shape.nt + values + varint_bytes;
    std::size_t exact_index = 0;

    const TimeOrder to(shape.nt);
    bool needed[64];
    std::fill(needed, needed + 64, only_frame < 0);
    if (only_frame >= 0) {
        // The frame and, transitively, the frames it is predicted from (earlier in coding order).
        needed[only_frame] = true;
        for (int k = to.count - 1; k >= 0; --k) {
            const int t = to.order[k];
            if (!needed[t] || !flags[t]) continue;
            needed[to.lo[t]] = true;
            if (to.hi[t] >= 0) needed[to.hi[t]] = true;
        }
    }
    s.frames.resize(values);
    s.pt.resize(n);
    s.rr.resize(n);
    const float twoe = 2.0f * abs_bound;
    std::size_t code_pos = 0;
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        if (!needed[t]) {  // skip its codes, keeping the side streams in step
            for (std::size_t i = 0; i < n; ++i) {
                const std::int8_t c = codes[code_pos + i];
                if (c == code_varint)
                    varints.varint();
                else if (c == code_exact)
                    ++exact_index;
            }
            code_pos += n;
            continue;
        }
        float* recon = &s.frames[std::size_t(t) * n];
        if (flags[t]) {
            if (to.lo[t] < 0) r.fail("pred unit predicts its first frame in time");
            predict_time(to, s.frames.data(), n, t, s.pt.data());
        } else {
            std::fill(s.pt.begin(), s.pt.end(), 0.0f);
        }
        const float* pt = s.pt.data();
        float* rr = s.rr.data();
        const std::int8_t* ci = codes + code_pos;  // codes are in visiting order
        auto slow = [&](std::size_t i, const V3& pred) {
            for (int c = 0; c < 3; ++c) {
                const std::size_t j = 3 * i + std::size_t(c);
                const std::int8_t code = ci[c];
                if (code > code_exact) {
                    const float v = pred.c[c] + float(code) * twoe;
                    rr[j] = v;
                    recon[j] = pt[j] + v;
                } else if (code == code_varint) {
                    const float v = pred.c[c] + float(int(unzigzag(varints.varint()))) * twoe;
                    rr[j] = v;
                    recon[j] = pt[j] + v;
                } else {
                    if (exact_index >= exact_count) varints.fail("pred unit's exact stream ends early");
                    float e;
                    std::memcpy(&e, exacts + 4 * exact_index++, 4);
                    recon[j] = e;
                    rr[j] = e - pt[j];
                }
            }
        };
        traverse_space(rr, shape.nx, shape.ny, shape.nz, [&](std::size_t i, const V3& pred) {
            const std::int8_t c0 = ci[0], c1 = ci[1], c2 = ci[2];
            if (c0 > code_exact && c1 > code_exact && c2 > code_exact) {  // the common case
                float* r3 = rr + 3 * i;
                float* f3 = recon + 3 * i;
                const float* p3 = pt + 3 * i;
                const float v0 = pred.c[0] + float(c0) * twoe, v1 = pred.c[1] + float(c1) * twoe,
                            v2 = pred.c[2] + float(c2) * twoe;
                r3[0] = v0, r3[1] = v1, r3[2] = v2;
                f3[0] = p3[0] + v0, f3[1] = p3[1] + v1, f3[2] = p3[2] + v2;
            } else {
                slow(i, pred);
            }
            ci += 3;
        });
        code_pos += n;
    }
    const int t0 = only_frame >= 0 ? only_frame : 0, t1 = only_frame >= 0 ? only_frame + 1 : shape.nt;
    for (int t = t0; t < t1; ++t) {
        const float* f = &s.frames[std::size_t(t) * n];
        for (int z = 0; z < shape.nz; ++z)
            for (int y = 0; y < shape.ny; ++y)
                std::memcpy(out + std::size_t(t) * layout.frame + std::size_t(z) * layout.slice + std::size_t(y) * layout.row,
                            f + 3 * (std::size_t(z) * std::size_t(shape.ny) + std::size_t(y)) * std::size_t(shape.nx),
                            3 * std::size_t(shape.nx) * sizeof(float));
    }
}

}  // namespace loopfield::detail
