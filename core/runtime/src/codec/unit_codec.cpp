#include "unit_codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "bytes.hpp"
#include "half.hpp"
#include "loopfield/error.hpp"

namespace loopfield::detail {

namespace {

/// Calls f(t, z, y, src_offset, dst_offset) for every row of nx voxels.
template <class F>
void for_each_row(const UnitShape& s, const OutLayout& layout, int only_frame, F&& f) {
    const int t0 = only_frame >= 0 ? only_frame : 0, t1 = only_frame >= 0 ? only_frame + 1 : s.nt;
    for (int t = t0; t < t1; ++t)
        for (int z = 0; z < s.nz; ++z)
            for (int y = 0; y < s.ny; ++y) {
                const std::size_t src = ((std::size_t(t) * s.nz + z) * s.ny + y) * std::size_t(s.nx) * 3;
                const std::size_t dst = std::size_t(t) * layout.frame + std::size_t(z) * layout.slice +
                                        std::size_t(y) * layout.row;
                f(src, dst);
            }
}

bool constant_within(const float* in, const UnitShape& shape, float bound, float centre[3]) {
    float lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = in[c];
    const std::size_t n = shape.values();
    for (std::size_t i = 0; i < n; i += 3)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], in[i + c]);
            hi[c] = std::max(hi[c], in[i + c]);
        }
    for (int c = 0; c < 3; ++c) {
        centre[c] = float(0.5 * (double(lo[c]) + double(hi[c])));
        if (!(double(hi[c]) - centre[c] <= bound && double(centre[c]) - lo[c] <= bound)) return false;
    }
    return true;
}

void encode_half(const float* in, const UnitShape& shape, std::vector<std::uint8_t>& out) {
    const std::size_t n = shape.values();
    const std::size_t start = out.size();
    out.resize(start + 2 * n);
    for (std::size_t i = 0; i < n; ++i) {
        if (!(std::fabs(in[i]) <= half_max))
            throw Error("codec half: a velocity component is " + std::to_string(in[i]) +
                        ", beyond float16's range (65504); use raw or a lossy codec");
        const std::uint16_t h = float_to_half(in[i]);
        std::memcpy(&out[start + 2 * i], &h, 2);
    }
}

/// Range quantisation with `bits` per value; false when `bound` cannot be met.
bool encode_quant(const float* in, const UnitShape& shape, float bound, int bits, std::vector<std::uint8_t>& out) {
    const std::size_t n = shape.values();
    const float levels = float((1u << bits) - 1u);
    float lo[3], step[3];
    for (int c = 0; c < 3; ++c) {
        float l = in[c], h = in[c];
        for (std::size_t i = c; i < n; i += 3) l = std::min(l, in[i]), h = std::max(h, in[i]);
        lo[c] = l;
        step[c] = float((double(h) - double(l)) / levels);
        if (!std::isfinite(step[c])) return false;
        if (step[c] * 0.5f > bound) return false;
    }
    std::vector<std::uint8_t> body;
    body.resize(n * std::size_t(bits / 8));
    for (std::size_t i = 0; i < n; ++i) {
        const int c = int(i % 3);
        const float q = step[c] > 0.0f ? std::nearbyint((in[i] - lo[c]) / step[c]) : 0.0f;
        const std::uint32_t qi = std::uint32_t(std::clamp(q, 0.0f, levels));
        const float recon = lo[c] + float(qi) * step[c];
        if (!(std::fabs(double(recon) - double(in[i])) <= bound)) return false;
        if (bits == 8)
            body[i] = std::uint8_t(qi);
        else {
            const std::uint16_t q16 = std::uint16_t(qi);
            std::memcpy(&body[2 * i], &q16, 2);
        }
    }
    ByteWriter w(out);
    w.pod(std::uint8_t(bits));
    for (int c = 0; c < 3; ++c) w.pod(lo[c]), w.pod(step[c]);
    w.bytes(body.data(), body.size());
    return true;
}

void decode_quant(const std::uint8_t* payload, std::size_t size, const UnitShape& shape, float* out,
                  const OutLayout& layout, int only_frame, const char* what) {
    ByteReader r(payload, size, what);
    const int bits = r.pod<std::uint8_t>();
    if (bits != 8 && bits != 16) r.fail("quant unit has " + std::to_string(bits) + " bits, expected 8 or 16");
    float lo[3], step[3];
    for (int c = 0; c < 3; ++c) lo[c] = r.pod<float>(), step[c] = r.pod<float>();
    const std::size_t bytes_per = std::size_t(bits / 8);
    if (r.remaining() != shape.values() * bytes_per) r.fail("quant unit size does not match its brick");
    const std::uint8_t* q = r.take(r.remaining());
    for_each_row(shape, layout, only_frame, [&](std::size_t src, std::size_t dst) {
        for (int i = 0; i < shape.nx * 3; ++i) {
            const std::size_t k = src + std::size_t(i);
            std::uint32_t qi;
            if (bits == 8)
                qi = q[k];
            else {
                std::uint16_t q16;
                std::memcpy(&q16, q + 2 * k, 2);
                qi = q16;
            }
            out[dst + std::size_t(i)] = lo[i % 3] + float(qi) * step[i % 3];
        }
    });
}

}  // namespace

void encode_exact(const float* in, const UnitShape& shape, std::vector<std::uint8_t>& out) {
    ByteWriter(out).bytes(in, shape.values() * sizeof(float));
}

UnitMode encode_unit(Codec codec, const float* in, const UnitShape& shape, float abs_bound, int zstd_level,
                     std::vector<std::uint8_t>& out) {
    const bool lossy = codec_is_lossy(codec);
    float centre[3];
    // Quiet units: within the bound of one vector (lossy), or exactly constant (raw). Not for
    // half, whose every value is float16-rounded by definition.
    if (codec != Codec::half && constant_within(in, shape, lossy ? abs_bound : 0.0f, centre)) {
        ByteWriter(out).bytes(centre, sizeof centre);
        return UnitMode::constant;
    }
    const std::size_t start = out.size();
    switch (codec) {
        case Codec::raw: encode_exact(in, shape, out); return UnitMode::coded;
        case Codec::half: encode_half(in, shape, out); return UnitMode::coded;
        case Codec::quant8:
            if (encode_quant(in, shape, abs_bound, 8, out)) return UnitMode::coded;
            out.resize(start);
            [[fallthrough]];
        case Codec::quant16:
            if (encode_quant(in, shape, abs_bound, 16, out)) return UnitMode::coded;
            out.resize(start);
            encode_exact(in, shape, out);
            return UnitMode::exact;
        case Codec::zfp3d:
        case Codec::zfp4d: zfp_encode(codec == Codec::zfp4d, in, shape, abs_bound, out); return UnitMode::coded;
        case Codec::pred: pred_encode(in, shape, abs_bound, zstd_level, out); return UnitMode::detail_frames_xyz;
    }
    throw Error("codec: unknown codec value " + std::to_string(int(codec)));
}

void decode_unit(Codec codec, UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what) {
    if (mode == UnitMode::constant) {
        if (size != 3 * sizeof(float)) throw Error(std::string(what) + ": constant unit is not 12 bytes");
        float v[3];
        std::memcpy(v, payload, sizeof v);
        for_each_row(shape, layout, only_frame, [&](std::size_t, std::size_t dst) {
            for (int x = 0; x < shape.nx; ++x)
                for (int c = 0; c < 3; ++c) out[dst + std::size_t(x) * 3 + std::size_t(c)] = v[c];
        });
        return;
    }
    const bool exact = mode == UnitMode::exact || codec == Codec::raw;
    if (exact || codec == Codec::half) {
        const std::size_t bytes_per = exact ? 4 : 2;
        if (size != shape.values() * bytes_per)
            throw Error(std::string(what) + ": unit holds " + std::to_string(size) + " bytes, its brick needs " +
                        std::to_string(shape.values() * bytes_per));
        for_each_row(shape, layout, only_frame, [&](std::size_t src, std::size_t dst) {
            if (exact) {
                std::memcpy(out + dst, payload + src * 4, std::size_t(shape.nx) * 3 * sizeof(float));
                return;
            }
            for (int i = 0; i < shape.nx * 3; ++i) {
                std::uint16_t h;
                std::memcpy(&h, payload + (src + std::size_t(i)) * 2, 2);
                out[dst + std::size_t(i)] = half_to_float(h);
            }
        });
        return;
    }
    switch (codec) {
        case Codec::quant8:
        case Codec::quant16: decode_quant(payload, size, shape, out, layout, only_frame, what); return;
        case Codec::zfp3d:
        case Codec::zfp4d: zfp_decode(codec == Codec::zfp4d, payload, size, shape, out, layout, only_frame, what); return;
        case Codec::pred:
            if (frame_streams(mode))
                pred_decode(mode, payload, size, shape, abs_bound, out, layout, only_frame, what);
            else
                pred_decode_single_stream(payload, size, shape, abs_bound, out, layout, only_frame, what);
            return;
        default: break;
    }
    throw Error(std::string(what) + ": unknown codec value " + std::to_string(int(codec)));
}

std::size_t max_payload_bytes(const UnitShape& shape) {
    // The exact fallback is the largest legitimate payload; coded payloads that would be
    // larger are replaced by it. Headroom covers codec headers on tiny units.
    return shape.values() * sizeof(float) + 4096;
}

}  // namespace loopfield::detail
