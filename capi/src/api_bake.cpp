// loopfield C ABI — bake, encode and measure.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "errors.hpp"
#include "handles.hpp"
#include "loopfield/choose.hpp"
#include "loopfield/error.hpp"
#include "loopfield/pipeline.hpp"
#include "bake_options.hpp"

using namespace loopfield;
using namespace loopfield::capi;

namespace {

lf_sequence_t& deref(lf_sequence sequence, const char* what) {
    require(sequence, what);
    return *sequence;
}

// Option errors are the caller's arguments; errors after this point are the input's. The choices
// made from the input's frames read them: the caller holds the input's lock.
BakePlan make_plan(lf_sequence_t& input, const lf_bake_options& options) {
    try {
        return plan_bake(*input.source, to_bake_options(options));
    } catch (const Failure&) {
        throw;
    } catch (const Error& e) {
        throw Failure(LF_ERROR_INVALID_ARGUMENT, e.what());
    }
}

EncodeOptions make_encode_options(const lf_encode_options* encode) {
    EncodeOptions e = to_encode_options(read_struct(encode, default_encode_options(), "lf_encode_options"));
    try {
        e.validate();
    } catch (const Error& error) {
        throw Failure(LF_ERROR_INVALID_ARGUMENT, error.what());
    }
    return e;
}

}  // namespace

extern "C" {

LF_API lf_result LF_CALL lf_bake_options_default(lf_bake_options* options) {
    LF_ENTRY_BEGIN
    write_defaults(options, default_bake_options(), older_bake_options_sizes);
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_encode_options_default(lf_encode_options* options) {
    LF_ENTRY_BEGIN
    write_defaults(options, default_encode_options());
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_bake_plan(lf_sequence input, const lf_bake_options* options, lf_bake_plan_info* out) {
    LF_ENTRY_BEGIN
    lf_sequence_t& in = deref(input, "input");
    require(out, "out");
    // Two sizes have shipped: the whole struct, and the first one, which ends at cover_groups.
    constexpr std::uint32_t first_size = offsetof(lf_bake_plan_info, start);
    if (out->size != sizeof(lf_bake_plan_info) && out->size != first_size)
        throw Failure(LF_ERROR_STRUCT_SIZE, "out->size is " + std::to_string(out->size) + ", expected " +
                                                std::to_string(sizeof(lf_bake_plan_info)) + " (or " +
                                                std::to_string(first_size) + ", the struct as first shipped)");
    const lf_bake_options c = read_bake_options(options);
    std::unique_lock<std::mutex> lock(in.mutex);
    const BakePlan plan = make_plan(in, c);
    lock.unlock();
    lf_bake_plan_info info{};
    info.size = out->size;
    info.loop = plan.frame_count();
    info.required_frames = plan.required_frames();
    info.block_count = std::int32_t(plan.blocks().size());
    info.uncovered_voxels = plan.uncovered_voxels();
    info.cover_groups = plan.group_count();
    info.start = plan.schedule().options().start;
    info.step = plan.schedule().options().step;
    std::memcpy(out, &info, out->size);
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

LF_API lf_result LF_CALL lf_bake(lf_sequence input, const lf_bake_options* options, const lf_encode_options* encode,
                                 lf_field* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    lf_sequence_t& in = deref(input, "input");
    const lf_bake_options c = read_bake_options(options);
    const EncodeOptions e = make_encode_options(encode);
    BakeProgress progress(c);
    std::lock_guard<std::mutex> lock(in.mutex);
    const BakePlan plan = make_plan(in, c);
    std::shared_ptr<const Field> field = bake_field(*in.source, plan, e, progress.control(), in.name);
    *out = new_field_handle(std::move(field), to_sampler_options(default_field_options()));
    LF_ENTRY_END(LF_ERROR_INVALID_INPUT)
}

LF_API lf_result LF_CALL lf_bake_to_sequence(lf_sequence input, const lf_bake_options* options, lf_sequence* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    lf_sequence_t& in = deref(input, "input");
    const lf_bake_options c = read_bake_options(options);
    BakeProgress progress(c);
    std::lock_guard<std::mutex> lock(in.mutex);
    const BakePlan plan = make_plan(in, c);
    Sequence looped = bake_sequence(*in.source, plan, progress.control());
    auto handle = std::make_unique<lf_sequence_t>();
    handle->source = std::make_unique<SequenceSource>(std::move(looped));
    *out = handle.release();
    LF_ENTRY_END(LF_ERROR_INVALID_INPUT)
}

LF_API lf_result LF_CALL lf_encode(lf_sequence frames, const lf_encode_options* encode, lf_field* out) {
    LF_ENTRY_BEGIN
    require(out, "out");
    *out = nullptr;
    lf_sequence_t& in = deref(frames, "frames");
    const EncodeOptions e = make_encode_options(encode);
    std::lock_guard<std::mutex> lock(in.mutex);
    *out = new_field_handle(encode_frames(*in.source, e), to_sampler_options(default_field_options()));
    LF_ENTRY_END(LF_ERROR_INVALID_INPUT)
}

LF_API lf_result LF_CALL lf_measure_loop(lf_sequence loop, lf_sequence input, int32_t start, int32_t count,
                                         int32_t periodic, lf_metrics* out) {
    LF_ENTRY_BEGIN
    lf_sequence_t& l = deref(loop, "loop");
    lf_sequence_t& in = deref(input, "input");
    require(out, "out");
    // Three sizes have shipped: the whole struct; the first one, which ends at input_step_rms_median;
    // and the second, which ends at input_step_rms_max.
    constexpr std::uint32_t first_size = offsetof(lf_metrics, seam_excess);
    constexpr std::uint32_t second_size = offsetof(lf_metrics, divergence_interior_ratio);
    if (out->size != sizeof(lf_metrics) && out->size != first_size && out->size != second_size)
        throw Failure(LF_ERROR_STRUCT_SIZE, "out->size is " + std::to_string(out->size) + ", expected " +
                                                std::to_string(sizeof(lf_metrics)) + " (or " +
                                                std::to_string(first_size) + " or " + std::to_string(second_size) +
                                                ", the struct as shipped before)");
    LoopMetrics m;
    if (&l == &in) {
        std::lock_guard<std::mutex> lock(l.mutex);
        m = measure_loop_from(*l.source, *in.source, start, count, periodic != 0);
    } else {
        std::scoped_lock lock(l.mutex, in.mutex);
        m = measure_loop_from(*l.source, *in.source, start, count, periodic != 0);
    }
    lf_metrics value = from_metrics(m);
    value.size = out->size;
    std::memcpy(out, &value, out->size);  // an older caller's struct gets its own fields only
    LF_ENTRY_END(LF_ERROR_INVALID_ARGUMENT)
}

}  // extern "C"
