// zfp (fixed accuracy) per unit, decoding (the payload: zfp_common.hpp).
#include <cstring>
#include <memory>
#include <string>

#include "bytes.hpp"
#include "loopfield/error.hpp"
#include "unit_codec.hpp"
#include "zfp_common.hpp"

namespace loopfield::detail {

using namespace zfp_unit;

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
