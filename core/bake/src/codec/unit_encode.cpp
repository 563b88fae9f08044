// Encoding of one unit by every codec (decoding: core/runtime/src/codec/unit_codec.cpp).
#include "codec/unit_encode.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "codec/bytes.hpp"
#include "codec/half.hpp"
#include "loopfield/error.hpp"

namespace loopfield::detail {

namespace {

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

}  // namespace loopfield::detail
