#include "bake_options.hpp"

#include <cstddef>
#include <cstring>
#include <string>

#include "errors.hpp"

namespace loopfield::capi {

// The enum values of the header and of the core are the same numbers; checked here once.
static_assert(int(ScheduleKind::simple) == LF_SCHEDULE_SIMPLE && int(ScheduleKind::crossfade) == LF_SCHEDULE_CROSSFADE &&
              int(ScheduleKind::staggered) == LF_SCHEDULE_STAGGERED);
static_assert(int(Fill::zero) == LF_FILL_ZERO && int(Fill::simple) == LF_FILL_SIMPLE &&
              int(Fill::nearest) == LF_FILL_NEAREST && int(Fill::blend) == LF_FILL_BLEND);
static_assert(int(Overlap::average) == LF_OVERLAP_AVERAGE && int(Overlap::smooth) == LF_OVERLAP_SMOOTH);
static_assert(ScheduleOptions::default_seam_blend == LF_SEAM_BLEND_DEFAULT);

lf_input_options default_input_options() {
    const Grid placement;
    lf_input_options o{};
    o.size = sizeof(o);
    for (int i = 0; i < 3; ++i) o.origin[i] = placement.origin[i];
    o.voxel_size = placement.voxel_size;
    o.fps = Sequence{}.fps;
    o.format = nullptr;
    o.exr_tiles_x = 0;
    o.exr_slices = 0;
    return o;
}

lf_bake_options default_bake_options() {
    const BakeOptions d;
    lf_bake_options o{};
    o.size = sizeof(o);
    o.schedule = std::int32_t(d.schedule.kind);
    o.loop = d.schedule.loop;
    o.start = d.schedule.start;
    o.blend = d.schedule.blend;
    o.step = LF_STEP_FIT;
    o.flowline = nullptr;
    o.flowline_count = 0;
    o.blocks = d.blocks;
    o.block_size = d.block_size;
    o.fill = std::int32_t(d.fill);
    o.threads = d.threads;
    o.progress = nullptr;
    o.user_data = nullptr;
    o.overlap = std::int32_t(d.overlap);
    o.seam_blend = d.schedule.seam_blend;
    o.keep_variance = d.keep_variance ? 1 : 0;
    o.project = d.project ? 1 : 0;
    o.phase = std::int32_t(d.phase);
    o.placement = std::int32_t(d.placement);
    o.search_start = d.search.start ? 1 : 0;
    o.loop_min = d.search.loop_min;
    o.loop_max = d.search.loop_max;
    o.flowline_auto = d.auto_flowline ? 1 : 0;
    return o;
}

lf_encode_options default_encode_options() {
    const EncodeOptions d;
    lf_encode_options o{};
    o.size = sizeof(o);
    o.codec = std::int32_t(d.codec);
    o.tolerance = d.tolerance;
    o.brick = d.brick;
    o.frames_per_group = d.frames_per_group;
    o.threads = d.threads;
    o.zstd_level = d.zstd_level;
    return o;
}

lf_bake_options read_bake_options(const lf_bake_options* in) {
    // The first release's callers keep the paper's loop in the fields added since; the second's
    // get the defaults.
    lf_bake_options out = read_struct(in, default_bake_options(), "lf_bake_options", older_bake_options_sizes);
    if (in && in->size == older_bake_options_sizes[0]) {
        out.overlap = LF_OVERLAP_AVERAGE;
        out.seam_blend = 0;
        out.keep_variance = 0;
        out.project = 0;
    }
    return out;
}

BakeOptions to_bake_options(const lf_bake_options& o) {
    BakeOptions b;
    b.schedule.kind = checked_enum<ScheduleKind>(o.schedule, LF_SCHEDULE_STAGGERED, "lf_bake_options.schedule");
    b.schedule.loop = o.loop;
    b.schedule.start = o.start;
    b.schedule.blend = o.blend;
    b.schedule.step = o.step == LF_STEP_FIT ? ScheduleOptions::fit_step : o.step;
    b.schedule.seam_blend = o.seam_blend;
    b.overlap = checked_enum<Overlap>(o.overlap, LF_OVERLAP_SMOOTH, "lf_bake_options.overlap");
    b.keep_variance = o.keep_variance != 0;
    b.project = o.project != 0;
    b.phase = checked_enum<Phase>(o.phase, LF_PHASE_FLOW, "lf_bake_options.phase");
    b.placement = checked_enum<Placement>(o.placement, LF_PLACEMENT_ADAPTIVE, "lf_bake_options.placement");
    b.search.start = o.search_start != 0;
    b.search.loop_min = o.loop_min;
    b.search.loop_max = o.loop_max;
    b.auto_flowline = o.flowline_auto != 0;
    if (o.flowline_count < 0)
        throw Failure(LF_ERROR_INVALID_ARGUMENT,
                      "lf_bake_options.flowline_count is " + std::to_string(o.flowline_count) + ", negative");
    if (o.flowline_count > 0) require(o.flowline, "lf_bake_options.flowline");
    for (std::int32_t i = 0; i < o.flowline_count; ++i)
        b.flowline.points.emplace_back(o.flowline[3 * i], o.flowline[3 * i + 1], o.flowline[3 * i + 2]);
    b.blocks = o.blocks;
    b.block_size = o.block_size;
    b.fill = checked_enum<Fill>(o.fill, LF_FILL_BLEND, "lf_bake_options.fill");
    b.threads = o.threads;
    return b;
}

EncodeOptions to_encode_options(const lf_encode_options& o) {
    EncodeOptions e;
    e.codec = checked_enum<Codec>(o.codec, LF_CODEC_PRED, "lf_encode_options.codec");
    e.tolerance = o.tolerance;
    e.brick = o.brick;
    e.frames_per_group = o.frames_per_group;
    e.threads = o.threads;
    e.zstd_level = o.zstd_level;
    return e;
}

lf_metrics from_metrics(const LoopMetrics& m) {
    // lf_metrics declares the list's fields in its order, the last one last.
    static_assert(sizeof(lf_metrics) == offsetof(lf_metrics, divergence_faces_ratio) + sizeof(double));
    lf_metrics o{};
    o.size = sizeof(o);
#define LOOPFIELD_COPY_METRIC(type, name, what) o.name = m.name;
    LOOPFIELD_LOOP_METRICS(LOOPFIELD_COPY_METRIC)
#undef LOOPFIELD_COPY_METRIC
    return o;
}

BakeProgress::BakeProgress(const lf_bake_options& options)
    : callback_(options.progress), user_data_(options.user_data) {}

BakeControl BakeProgress::control() {
    BakeControl c;
    c.cancel = &cancel_;
    if (callback_)
        c.progress = [this](int done, int total) {
            if (callback_(user_data_, done, total) != 0) cancel_ = true;
        };
    return c;
}

}  // namespace loopfield::capi
