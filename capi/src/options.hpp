// loopfield C ABI — the runtime's C structs and enums, to and from the core's types.
#pragma once

#include "errors.hpp"
#include "loopfield.h"
#include "loopfield/codec.hpp"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::capi {

Grid to_grid(const lf_grid* grid);  // null-checked; validated later by whoever uses it
lf_grid from_grid(const Grid& grid);

lf_field_options default_field_options();
/// lf_field_options of the first release (ending before verify) and the second (before decode_threads).
inline constexpr OlderSizes<2> older_field_options_sizes{16, 24};
/// The caller's lf_field_options over the defaults (NULL: the defaults): sizeof, or one of the
/// older sizes, whose fields past the caller's end keep their defaults.
lf_field_options read_field_options(const lf_field_options* options);

SamplerOptions to_sampler_options(const lf_field_options& options);
/// LF_BUFFER_COPY or LF_BUFFER_BORROW; throws Failure(LF_ERROR_INVALID_ARGUMENT) on any other value.
BufferMode to_buffer_mode(std::int32_t buffer_mode);

}  // namespace loopfield::capi
