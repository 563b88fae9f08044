// zfp (fixed accuracy) per unit: one 3D stream per frame and component, or one 4D
// stream (x, y, z, time) per component. Payload: f64 accuracy, varint stream sizes, streams.
#include <zfp.h>

#include <cstring>
#include <memory>
#include <string>

#include "bytes.hpp"
#include "loopfield/error.hpp"
#include "unit_codec.hpp"

namespace loopfield::detail {

namespace {

struct ZfpStream {
    zfp_stream* zfp = zfp_stream_open(nullptr);
    ZfpStream() = default;
    ZfpStream(const ZfpStream&) = delete;
    ZfpStream& operator=(const ZfpStream&) = delete;
    ~ZfpStream() { zfp_stream_close(zfp); }
};

struct FieldFree {
    void operator()(zfp_field* f) const { zfp_field_free(f); }
};
using ZfpField = std::unique_ptr<zfp_field, FieldFree>;

/// One field over `base` with strides (in floats) for a 3D frame or a 4D unit.
ZfpField make_field(bool four_d, float* base, const UnitShape& s, std::ptrdiff_t sy, std::ptrdiff_t sz,
                    std::ptrdiff_t st) {
    if (four_d) {
        ZfpField f(zfp_field_4d(base, zfp_type_float, std::size_t(s.nx), std::size_t(s.ny), std::size_t(s.nz),
                                std::size_t(s.nt)));
        zfp_field_set_stride_4d(f.get(), 3, sy, sz, st);
        return f;
    }
    ZfpField f(zfp_field_3d(base, zfp_type_float, std::size_t(s.nx), std::size_t(s.ny), std::size_t(s.nz)));
    zfp_field_set_stride_3d(f.get(), 3, sy, sz);
    return f;
}

}  // namespace

void zfp_encode(bool four_d, const float* in, const UnitShape& shape, double accuracy,
                std::vector<std::uint8_t>& out) {
    four_d = four_d && shape.nt > 1;
    const std::ptrdiff_t sy = 3 * shape.nx, sz = sy * shape.ny, st = sz * shape.nz;
    const int frames = four_d ? 1 : shape.nt;
    ZfpStream zs;
    zfp_stream_set_accuracy(zs.zfp, accuracy);
    std::vector<std::vector<std::uint8_t>> streams;
    for (int t = 0; t < frames; ++t)
        for (int c = 0; c < 3; ++c) {
            float* base = const_cast<float*>(in) + std::ptrdiff_t(t) * st + c;  // zfp only reads when compressing
            ZfpField f = make_field(four_d, base, shape, sy, sz, st);
            std::vector<std::uint8_t> buffer(zfp_stream_maximum_size(zs.zfp, f.get()));
            bitstream* bs = stream_open(buffer.data(), buffer.size());
            zfp_stream_set_bit_stream(zs.zfp, bs);
            zfp_stream_rewind(zs.zfp);
            const std::size_t bytes = zfp_compress(zs.zfp, f.get());
            stream_close(bs);
            if (bytes == 0) throw Error("codec zfp: compression failed");
            buffer.resize(bytes);
            streams.push_back(std::move(buffer));
        }
    ByteWriter w(out);
    w.pod(accuracy);
    for (const auto& s : streams) w.varint(s.size());
    for (const auto& s : streams) w.bytes(s.data(), s.size());
}

void zfp_decode(bool four_d, const std::uint8_t* payload, std::size_t size, const UnitShape& shape, float* out,
                const OutLayout& layout, int only_frame, const char* what) {
    four_d = four_d && shape.nt > 1;
    ByteReader r(payload, size, what);
    const double accuracy = r.pod<double>();
    if (!(accuracy > 0.0 && accuracy < 1e30)) r.fail("zfp unit has accuracy " + std::to_string(accuracy));
    const int frames = four_d ? 1 : shape.nt;
    const std::size_t count = std::size_t(frames) * 3;
    std::size_t sizes[3 * 64];
    for (std::size_t i = 0; i < count; ++i) sizes[i] = std::size_t(r.varint());
    ZfpStream zs;
    zfp_stream_set_accuracy(zs.zfp, accuracy);
    thread_local std::vector<std::uint8_t> scratch;
    for (int t = 0; t < frames; ++t)
        for (int c = 0; c < 3; ++c) {
            const std::size_t n = sizes[std::size_t(t) * 3 + std::size_t(c)];
            const std::uint8_t* src = r.take(n);
            if (!four_d && only_frame >= 0 && t != only_frame) continue;
            float* base = out + std::size_t(t) * layout.frame + std::size_t(c);
            ZfpField f = make_field(four_d, base, shape, std::ptrdiff_t(layout.row), std::ptrdiff_t(layout.slice),
                                    std::ptrdiff_t(layout.frame));
            // zfp reads without bounds checks: give it a zero-padded copy of its largest possible size.
            const std::size_t capacity = zfp_stream_maximum_size(zs.zfp, f.get());
            if (n > capacity) r.fail("zfp stream larger than its brick allows");
            scratch.assign(capacity + 64, 0);
            std::memcpy(scratch.data(), src, n);
            bitstream* bs = stream_open(scratch.data(), scratch.size());
            zfp_stream_set_bit_stream(zs.zfp, bs);
            zfp_stream_rewind(zs.zfp);
            const std::size_t used = zfp_decompress(zs.zfp, f.get());
            stream_close(bs);
            if (used == 0) r.fail("zfp decompression failed");
        }
    if (r.remaining() != 0) r.fail("zfp unit has trailing bytes");
}

}  // namespace loopfield::detail
