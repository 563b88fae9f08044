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

void decode_unit(Codec codec, UnitMode mode, const std::uint8_t* payload, std::size_t size, const UnitShape& shape,
                 float abs_bound, float* out, const OutLayout& layout, int only_frame, const char* what,
                 KeptDetails* kept) {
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
                pred_decode(mode, payload, size, shape, abs_bound, out, layout, only_frame, what, kept);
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
