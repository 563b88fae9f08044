// zfp (fixed accuracy) per unit: one 3D stream per frame and component, or one 4D stream
// (x, y, z, time) per component. Payload: f64 accuracy, varint stream sizes, streams. What the
// encoder (core/bake/src/codec/zfp_encode.cpp) and decoder (zfp_codec.cpp) share.
#pragma once

#include <cstddef>
#include <memory>

#include <zfp.h>

#include "unit_codec.hpp"

namespace loopfield::detail::zfp_unit {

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
inline ZfpField make_field(bool four_d, float* base, const UnitShape& s, std::ptrdiff_t sy, std::ptrdiff_t sz,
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


}  // namespace loopfield::detail::zfp_unit
