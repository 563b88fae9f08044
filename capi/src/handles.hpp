// loopfield C ABI — what the opaque handles hold.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "loopfield.h"
#include "loopfield/field.hpp"
#include "loopfield/sampler.hpp"
#include "loopfield/grid.hpp"

/// A FrameSource; sources are single-threaded, so every use takes the mutex.
struct lf_sequence_t {
    std::mutex mutex;
    std::unique_ptr<loopfield::FrameSource> source;
    std::string name;  // the path it was read from, recorded in a baked asset's provenance ("" for memory)
};

/// A field, reference counted, with the samplers its sampling calls lease.
struct lf_field_t {
    lf_field_t(std::shared_ptr<const loopfield::Field> f, const loopfield::SamplerOptions& options, int decode_threads)
        : field(std::move(f)), samplers(field, options), decode_threads(decode_threads) {}
    std::atomic<std::int32_t> references{1};
    std::shared_ptr<const loopfield::Field> field;
    loopfield::SamplerPool samplers;
    int decode_threads;  // lf_field_options.decode_threads: 0 all cores
};

namespace loopfield::capi {

/// A new handle for a field (one reference), sampled with `options`, decoding frames on
/// `decode_threads` threads.
inline lf_field new_field_handle(std::shared_ptr<const Field> field, const SamplerOptions& options,
                                 int decode_threads = 1) {
    return new lf_field_t(std::move(field), options, decode_threads);
}

}  // namespace loopfield::capi

/// One caller's sampler (lf_sampler_create): used by one thread at a time, so no lock.
struct lf_sampler_t {
    loopfield::Sampler sampler;
};

/// One caller's frame player (lf_player_create): used by one thread at a time, so no lock.
struct lf_player_t {
    loopfield::FramePlayer player;
};

