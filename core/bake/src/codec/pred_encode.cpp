// `pred`'s encoder: quantised details in the coding order of codec/pred_common.hpp, entropy-coded
// by zstd one frame at a time (the payload is described there).
#define ZSTD_STATIC_LINKING_ONLY  // ZSTD_compressSequences, magicless frames: zstd is linked statically
#include <zstd.h>

#include <algorithm>
#include <bitset>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "codec/bytes.hpp"
#include "codec/pred_common.hpp"
#include "loopfield/error.hpp"

namespace loopfield::detail {

using namespace pred;

namespace {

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

struct ZstdEncoder {
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZstdEncoder() = default;
    ZstdEncoder(const ZstdEncoder&) = delete;
    ZstdEncoder& operator=(const ZstdEncoder&) = delete;
    ~ZstdEncoder() { ZSTD_freeCCtx(c); }
};
thread_local ZstdEncoder zstd;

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
/// there, literals alone decode much faster for a few more bytes (bench/field measures the trade).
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
            // adds to it must save a tenth of the frame's bits, or the frame is coded alone (a
            // slightly larger asset for a faster one-frame decode).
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

}  // namespace loopfield::detail
