#include "options.hpp"

#include <cstddef>
#include <cstring>
#include <string>

#include "errors.hpp"
#include "loopfield/sampler.hpp"

namespace loopfield::capi {

Grid to_grid(const lf_grid* grid) {
    require(grid, "grid");
    Grid g;
    g.dims = {grid->dims[0], grid->dims[1], grid->dims[2]};
    g.origin = {grid->origin[0], grid->origin[1], grid->origin[2]};
    g.voxel_size = grid->voxel_size;
    return g;
}

lf_grid from_grid(const Grid& g) {
    return lf_grid{{g.dims.x, g.dims.y, g.dims.z}, {g.origin.x, g.origin.y, g.origin.z}, g.voxel_size};
}

lf_field_options default_field_options() {
    const SamplerOptions d;
    lf_field_options o{};
    o.size = sizeof(o);
    o.border = std::int32_t(d.border);
    o.cache_bytes = d.cache_bytes;
    o.verify = 0;  // each unit's checksum at its first decode
    o.map = 0;     // read the file: nothing done to it after the open reaches the field
    o.decode_threads = 1;  // the caller's thread only, as an engine's render thread expects
    return o;
}

lf_field_options read_field_options(const lf_field_options* in) {
    static_assert(older_field_options_sizes[0] == offsetof(lf_field_options, verify) &&
                  older_field_options_sizes[1] == offsetof(lf_field_options, decode_threads));
    return read_struct(in, default_field_options(), "lf_field_options", older_field_options_sizes);
}

// The enum values of the header and of the core are the same numbers; checked here once.
static_assert(int(Codec::raw) == LF_CODEC_RAW && int(Codec::half) == LF_CODEC_HALF && int(Codec::quant8) == LF_CODEC_QUANT8 &&
              int(Codec::quant16) == LF_CODEC_QUANT16 && int(Codec::zfp3d) == LF_CODEC_ZFP3D &&
              int(Codec::zfp4d) == LF_CODEC_ZFP4D && int(Codec::pred) == LF_CODEC_PRED);
static_assert(int(Border::clamp) == LF_BORDER_CLAMP && int(Border::zero) == LF_BORDER_ZERO);

SamplerOptions to_sampler_options(const lf_field_options& o) {
    SamplerOptions s;
    s.border = checked_enum<Border>(o.border, LF_BORDER_ZERO, "lf_field_options.border");
    s.cache_bytes = std::size_t(o.cache_bytes);
    return s;
}

BufferMode to_buffer_mode(std::int32_t buffer_mode) {
    if (buffer_mode == LF_BUFFER_COPY) return BufferMode::copy;
    if (buffer_mode == LF_BUFFER_BORROW) return BufferMode::borrow;
    throw Failure(LF_ERROR_INVALID_ARGUMENT, "buffer_mode is " + std::to_string(buffer_mode) +
                                                 ", not LF_BUFFER_COPY (0) or LF_BUFFER_BORROW (1)");
}

}  // namespace loopfield::capi
