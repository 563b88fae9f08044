// zfp (fixed accuracy) per unit, encoding (the payload: core/runtime/src/codec/zfp_common.hpp).
#include <string>
#include <vector>

#include "codec/bytes.hpp"
#include "codec/unit_encode.hpp"
#include "codec/zfp_common.hpp"
#include "loopfield/error.hpp"

namespace loopfield::detail {

using namespace zfp_unit;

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

}  // namespace loopfield::detail
