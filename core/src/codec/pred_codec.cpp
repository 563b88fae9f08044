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
// Per frame and component the encoder keeps time prediction only when it pays.
// Codes, side streams and flags are compressed together by zstd.
//
// Decoding one frame touches only the frames it was predicted from (at most
// log2(frames_per_group) + 1 frames), which keeps decode_frame cheap.
//
// Payload: varint varint_bytes, varint exact_count, then one zstd frame holding
// [nt flag bytes][codes, 1 byte per value][varints][exact float32s].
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
constexpr std::int8_t code_varint = -128;  // bin index in the varint stream
constexpr std::int8_t code_exact = -127;   // value in the exact stream
constexpr double varint_limit = 1073741824.0;  // 2^30

inline float interpolate(const float* a, std::ptrdiff_t step, int i, int s, int n) {
    if (i + s < n) {
        if (i >= 3 * s && i + 3 * s < n)
            return (-a[-3 * step] + 9.0f * a[-step] + 9.0f * a[step] - a[3 * step]) * 0.0625f;
        return 0.5f * (a[-step] + a[step]);
    }
    return a[-step];
}

inline int top_stride(int n) {
    int s = 1;
    while (s * 2 < n) s *= 2;
    return s;
}

/// Visits every voxel of an nx x ny x nz array once, coarse to fine, with the spatial
/// prediction from voxels visited before: visit(index, prediction).
template <class Visit>
inline void traverse_space(float* a, int nx, int ny, int nz, Visit&& visit) {
    visit(std::size_t(0), 0.0f);
    const std::ptrdiff_t sy = nx, sz = std::ptrdiff_t(nx) * ny;
    for (int s = top_stride(std::max({nx, ny, nz})); s >= 1; s /= 2) {
        for (int z = s; z < nz; z += 2 * s)
            for (int y = 0; y < ny; y += 2 * s)
                for (int x = 0; x < nx; x += 2 * s) {
                    const std::size_t i = std::size_t(x + y * sy + z * sz);
                    visit(i, interpolate(a + i, s * sz, z, s, nz));
                }
        for (int z = 0; z < nz; z += s)
            for (int y = s; y < ny; y += 2 * s)
                for (int x = 0; x < nx; x += 2 * s) {
                    const std::size_t i = std::size_t(x + y * sy + z * sz);
                    visit(i, interpolate(a + i, s * sy, y, s, ny));
                }
        for (int z = 0; z < nz; z += s)
            for (int y = 0; y < ny; y += s) {
                float* row = a + y * sy + z * sz;
                for (int x = s; x < nx; x += 2 * s) visit(std::size_t(row - a) + std::size_t(x), interpolate(row + x, s, x, s, nx));
            }
    }
}

/// Frames in coding order; parent_lo/hi are the frames a frame is predicted from (-1: none).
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

/// The time prediction of frame t for one component: frames are SoA [t][c][voxel].
void predict_time(const TimeOrder& to, const float* frames, std::size_t frame_stride, int t, std::size_t n, float* pt) {
    if (to.lo[t] < 0) {
        std::fill(pt, pt + n, 0.0f);
        return;
    }
    const float* a = frames + std::size_t(to.lo[t]) * frame_stride;
    if (to.hi[t] < 0) {
        std::copy(a, a + n, pt);
        return;
    }
    const float* b = frames + std::size_t(to.hi[t]) * frame_stride;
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

/// Codes one component of one frame: v original, pt time prediction (all zero when
/// time prediction is off); writes the reconstruction to `recon`. Returns a cost estimate.
double code_component(const float* v, const float* pt, float* rr, float* recon, int nx, int ny, int nz, float bound,
                      Streams& out) {
    const float twoe = 2.0f * bound;
    const double inv = twoe > 0.0f ? 1.0 / double(twoe) : 0.0;
    double cost = 0.0;
    ByteWriter varint_writer(out.varints);
    traverse_space(rr, nx, ny, nz, [&](std::size_t i, float pred) {
        const double diff = double(v[i] - pt[i]) - double(pred);
        const double qd = std::nearbyint(diff * inv);
        if (twoe > 0.0f && std::fabs(qd) < varint_limit) {
            const int q = int(qd);
            const float r = pred + float(q) * twoe;
            const float f = pt[i] + r;
            if (std::fabs(double(f) - double(v[i])) <= double(bound)) {
                rr[i] = r;
                recon[i] = f;
                if (q >= code_min && q <= code_max) {
                    out.codes.push_back(std::int8_t(q));
                    if (q != 0) cost += 1.0 + std::log2(double(std::abs(q)));
                } else {
                    out.codes.push_back(code_varint);
                    varint_writer.varint(zigzag(q));
                    cost += 16.0;
                }
                return;
            }
        }
        out.codes.push_back(code_exact);
        out.exacts.push_back(v[i]);
        recon[i] = v[i];
        rr[i] = v[i] - pt[i];
        cost += 40.0;
    });
    return cost;
}

/// Scratch reused by one thread (no allocation in steady state).
struct Scratch {
    std::vector<float> frames;  // reconstruction, SoA [t][c][voxel]
    std::vector<float> original;
    std::vector<float> pt, rr, recon_try;
    std::vector<std::uint8_t> raw;
    Streams with_time, without_time;
};
thread_local Scratch scratch;

struct ZstdContexts {
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZSTD_DCtx* d = ZSTD_createDCtx();
    ~ZstdContexts() {
        ZSTD_freeCCtx(c);
        ZSTD_freeDCtx(d);
    }
};
thread_local ZstdContexts zstd;

}  // namespace

void pred_encode(const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                 std::vector<std::uint8_t>& out) {
    const std::size_t n = shape.voxels(), frame_stride = 3 * n;
    Scratch& s = scratch;
    s.original.resize(shape.values());
    for (int t = 0; t < shape.nt; ++t)
        for (std::size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c)
                s.original[std::size_t(t) * frame_stride + std::size_t(c) * n + i] =
                    in[(std::size_t(t) * n + i) * 3 + std::size_t(c)];
    s.frames.assign(shape.values(), 0.0f);
    s.pt.resize(n);
    s.rr.resize(n);
    s.recon_try.resize(n);
    const TimeOrder to(shape.nt);
    std::vector<std::uint8_t> flags(std::size_t(shape.nt), 0);
    Streams all;
    all.codes.reserve(shape.values());
    std::vector<float> zeros(n, 0.0f);
    for (int k = 0; k < to.count; ++k) {
        const int t = to.order[k];
        for (int c = 0; c < 3; ++c) {
            const std::size_t off = std::size_t(t) * frame_stride + std::size_t(c) * n;
            const float* v = &s.original[off];
            float* recon = &s.frames[off];
            s.without_time.clear();
            const double cost_plain =
                code_component(v, zeros.data(), s.rr.data(), recon, shape.nx, shape.ny, shape.nz, abs_bound, s.without_time);
            bool use_time = false;
            if (to.lo[t] >= 0) {
                predict_time(to, s.frames.data() + std::size_t(c) * n, frame_stride, t, n, s.pt.data());
                s.with_time.clear();
                const double cost_time = code_component(v, s.pt.data(), s.rr.data(), s.recon_try.data(), shape.nx,
                                                        shape.ny, shape.nz, abs_bound, s.with_time);
                use_time = cost_time < cost_plain;
                if (use_time) std::copy(s.recon_try.begin(), s.recon_try.end(), recon);
            }
            const Streams& chosen = use_time ? s.with_time : s.without_time;
            if (use_time) flags[std::size_t(t)] |= std::uint8_t(1u << c);
            all.codes.insert(all.codes.end(), chosen.codes.begin(), chosen.codes.end());
            all.varints.insert(all.varints.end(), chosen.varints.begin(), chosen.varints.end());
            all.exacts.insert(all.exacts.end(), chosen.exacts.begin(), chosen.exacts.end());
        }
    }
    // Raw stream: flags, codes, varints, exacts.
    s.raw.clear();
    ByteWriter raw(s.raw);
    raw.bytes(flags.data(), flags.size());
    raw.bytes(all.codes.data(), all.codes.size());
    raw.bytes(all.varints.data(), all.varints.size());
    raw.bytes(all.exacts.data(), all.exacts.size() * sizeof(float));

    ByteWriter w(out);
    w.varint(all.varints.size());
    w.varint(all.exacts.size());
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
    const std::size_t n = shape.voxels(), frame_stride = 3 * n, values = shape.values();
    const std::uint64_t varint_bytes = r.varint(), exact_count = r.varint();
    if (varint_bytes > values * 10 || exact_count > values) r.fail("pred unit side streams larger than its brick");
    const std::size_t raw_size = std::size_t(shape.nt) + values + std::size_t(varint_bytes) + std::size_t(exact_count) * 4;
    Scratch& s = scratch;
    s.raw.resize(raw_size);
    const std::size_t got = ZSTD_decompressDCtx(zstd.d, s.raw.data(), raw_size, payload + (size - r.remaining()),
                                                r.remaining());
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
        // Mark the frame and, transitively, the frames it is predicted from (parents come earlier in order).
        needed[only_frame] = true;
        for (int k = to.count - 1; k >= 0; --k) {
            const int t = to.order[k];
            if (!needed[t]) continue;
            if (to.lo[t] >= 0 && (flags[t] & 7u)) needed[to.lo[t]] = true;
            if (to.hi[t] >= 0 && (flags[t] & 7u)) needed[to.hi[t]] = true;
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
            for (std::size_t i = 0; i < frame_stride; ++i) {
                const std::int8_t c = codes[code_pos + i];
                if (c == code_varint)
                    varints.varint();
                else if (c == code_exact)
                    ++exact_index;
            }
            code_pos += frame_stride;
            continue;
        }
        for (int c = 0; c < 3; ++c) {
            const std::size_t off = std::size_t(t) * frame_stride + std::size_t(c) * n;
            float* recon = &s.frames[off];
            const bool use_time = (flags[t] >> c) & 1u;
            if (use_time) {
                if (to.lo[t] < 0) r.fail("pred unit predicts its first frame in time");
                predict_time(to, s.frames.data() + std::size_t(c) * n, frame_stride, t, n, s.pt.data());
            } else {
                std::fill(s.pt.begin(), s.pt.end(), 0.0f);
            }
            const float* pt = s.pt.data();
            float* rr = s.rr.data();
            const std::int8_t* cc = codes + code_pos;
            std::size_t j = 0;
            traverse_space(rr, shape.nx, shape.ny, shape.nz, [&](std::size_t i, float pred) {
                const std::int8_t code = cc[j++];
                if (code > code_exact) {
                    const float v = pred + float(code) * twoe;
                    rr[i] = v;
                    recon[i] = pt[i] + v;
                } else if (code == code_varint) {
                    const float v = pred + float(unzigzag(varints.varint())) * twoe;
                    rr[i] = v;
                    recon[i] = pt[i] + v;
                } else {
                    if (exact_index >= exact_count) varints.fail("pred unit's exact stream ends early");
                    float e;
                    std::memcpy(&e, exacts + 4 * exact_index++, 4);
                    recon[i] = e;
                    rr[i] = e - pt[i];
                }
            });
            code_pos += n;
        }
    }
    const int t0 = only_frame >= 0 ? only_frame : 0, t1 = only_frame >= 0 ? only_frame + 1 : shape.nt;
    for (int t = t0; t < t1; ++t) {
        const float* f = &s.frames[std::size_t(t) * frame_stride];
        for (int z = 0; z < shape.nz; ++z)
            for (int y = 0; y < shape.ny; ++y) {
                const std::size_t src = (std::size_t(z) * shape.ny + std::size_t(y)) * std::size_t(shape.nx);
                float* dst = out + std::size_t(t) * layout.frame + std::size_t(z) * layout.slice + std::size_t(y) * layout.row;
                for (int x = 0; x < shape.nx; ++x)
                    for (int c = 0; c < 3; ++c) dst[3 * x + c] = f[std::size_t(c) * n + src + std::size_t(x)];
            }
    }
}

}  // namespace loopfield::detail
