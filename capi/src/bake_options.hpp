// loopfield C ABI — the bake's C structs and enums, to and from the core's types.
#pragma once

#include <atomic>
#include <cstddef>

#include "loopfield_bake.h"
#include "loopfield/bake.hpp"
#include "loopfield/codec.hpp"
#include "loopfield/metrics.hpp"
#include "options.hpp"

namespace loopfield::capi {

lf_input_options default_input_options();
lf_bake_options default_bake_options();
/// lf_bake_options of the first release (ending before overlap) and the second (before phase).
inline constexpr OlderSizes<2> older_bake_options_sizes{offsetof(lf_bake_options, overlap),
                                                        offsetof(lf_bake_options, phase)};
/// The caller's bake options over the defaults (null: the defaults); takes this header's size
/// and the older ones; the first release's callers get the paper's loop in the fields added since.
lf_bake_options read_bake_options(const lf_bake_options* options);
lf_encode_options default_encode_options();
/// The bake options of a (possibly null) C struct; throws Failure on a bad size or enum,
/// a null flow line with a nonzero count, or a negative count.
BakeOptions to_bake_options(const lf_bake_options& options);
EncodeOptions to_encode_options(const lf_encode_options& options);
lf_metrics from_metrics(const LoopMetrics& metrics);
/// Progress and cancellation of a bake: the C callback's nonzero return sets the flag.
struct BakeProgress {
    explicit BakeProgress(const lf_bake_options& options);
    BakeControl control();

private:
    lf_progress_fn callback_;
    void* user_data_;
    std::atomic<bool> cancel_{false};
};

}  // namespace loopfield::capi
