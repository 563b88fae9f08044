#include "plan_report.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "loopfield/encoder.hpp"
#include "loopfield/error.hpp"

namespace loopfield::cli {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The frames read for timing, handed out for any index the plan reads: bake() then does all its
// work but the reading, whose cost is what the frames' own reads measured.
class TimedFrames final : public FrameSource {
public:
    TimedFrames(const FrameSource& input, int first, std::vector<std::shared_ptr<const Frame>> frames)
        : grid_(input.grid()), fps_(input.fps()), count_(input.frame_count()), first_(first), frames_(std::move(frames)) {}
    const Grid& grid() const override { return grid_; }
    double fps() const override { return fps_; }
    int frame_count() const override { return count_; }
    std::shared_ptr<const Frame> load(int index) override {
        const long long n = (long long)(frames_.size());
        return frames_[std::size_t(positive_mod(index - first_, n))];
    }

private:
    Grid grid_;
    double fps_;
    int count_, first_;
    std::vector<std::shared_ptr<const Frame>> frames_;
};

std::string seconds_text(double s) {
    char buf[48];
    if (s < 1.0) std::snprintf(buf, sizeof buf, "%.2f s", s);
    else if (s < 120.0) std::snprintf(buf, sizeof buf, "%.1f s", s);
    else if (s < 7200.0) std::snprintf(buf, sizeof buf, "%.1f min", s / 60.0);
    else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600.0);
    return buf;
}

std::string percent_text(double share) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * share);
    return buf;
}

}  // namespace

std::string bytes_text(std::size_t bytes) {
    char buf[32];
    const double b = double(bytes);
    if (b >= 1024.0 * 1024 * 1024) std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
    else if (b >= 1024.0 * 1024) std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
    else if (b >= 1024.0) std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
    else std::snprintf(buf, sizeof buf, "%zu bytes", bytes);
    return buf;
}


TimeEstimate estimate_bake_time(FrameSource& input, const BakePlan& plan, const BakeMemory& memory,
                                const EncodeOptions* encode, const std::vector<ScalarSource*>& channels) {
    TimeEstimate e;
    const int start = plan.schedule().options().start, K = plan.frame_count();
    const int group = encode ? std::min(encode->frames_per_group, K) : 4;
    e.frames_timed = std::max(1, std::min(group, plan.schedule().span()));
    std::vector<std::shared_ptr<const Frame>> frames;
    auto t0 = Clock::now();
    for (int i = 0; i < e.frames_timed; ++i) frames.push_back(input.load(start + i));
    for (ScalarSource* channel : channels)  // a frame's load reads its channels too
        for (int i = 0; i < e.frames_timed; ++i) channel->load(start + i);
    e.read_per_frame = since(t0) / e.frames_timed;
    e.reads = memory.input_loads;
    e.read_seconds = e.read_per_frame * double(e.reads);

    // The first two output frames, from the frames in memory (bake() stops at the cancel flag).
    TimedFrames timed(input, start, frames);
    std::atomic<bool> stop{false};
    std::vector<double> done_at;
    t0 = Clock::now();
    try {
        bake(timed, plan, [](int, const Frame&) {},
             {[&](int done, int) {
                  done_at.push_back(since(t0));
                  if (done >= 2) stop = true;
              },
              &stop});
    } catch (const Cancelled&) {
    }
    e.frames_baked = int(done_at.size());
    e.bake_first = done_at.empty() ? 0.0 : done_at[0];
    e.bake_per_frame = done_at.size() >= 2 ? done_at[1] - done_at[0] : e.bake_first;
    e.bake_seconds = e.bake_first + e.bake_per_frame * (K - 1);

    if (encode) {
        std::vector<Frame> group_frames;
        for (const auto& f : frames) group_frames.push_back(*f);
        if (group_frames.size() < 2) group_frames.push_back(group_frames.front());  // K >= 2 for the encoder
        t0 = Clock::now();
        encode_field(plan.grid(), input.fps(), group_frames, *encode);
        e.encode_per_frame = since(t0) / double(group_frames.size());
        e.encode_seconds = e.encode_per_frame * K;
    }
    e.total_seconds = e.read_seconds + e.bake_seconds + e.encode_seconds;
    std::string with_channels;
    for (const ScalarSource* channel : channels) with_channels += (with_channels.empty() ? " with " : ", ") + channel->name();
    e.basis = "reading: " + std::to_string(e.frames_timed) + " input frames" + with_channels + " timed from frame " +
              std::to_string(start) + ", times the " + std::to_string(e.reads) +
              " loads the plan makes (a cold disk cache reads slower); " + "blending: the first " +
              std::to_string(e.frames_baked) + " output frames baked from those frames in memory" +
              (channels.empty() ? "" : " (the velocity's; the channels' blending and the VDB sequence's writing are not timed)") + "; " +
              (encode ? "encoding: one group of " + std::to_string(e.frames_timed) + " frames encoded with the bake's codec"
                      : std::string("no encoding (.npy output; writing not timed)"));
    return e;
}

void print_dry_run(const DryRun& d) {
    const BakePlan& plan = *d.plan;
    const BakeCoverage& c = d.coverage;
    const BakeMemory& m = d.memory;
    const TimeEstimate& t = d.time;
    std::printf("frames  needs %d of the %d input frames: reads frames %d..%d (K = %d, span %d)\n",
                plan.required_frames(), d.input_frames, c.first_frame, c.first_frame + c.frame_count - 1, plan.frame_count(),
                c.frame_count);
    if (plan.schedule().options().kind == ScheduleKind::staggered) {
        std::printf("blocks  %d blocks of %d voxels along the flow line: %zu of %zu voxels covered, %zu uncovered\n", c.blocks,
                    plan.options().block_size, c.covered_voxels, c.voxels, c.uncovered_voxels);
        std::printf("edge    %d of %d blocks have their centre outside the grid's voxel centres (%d wholly outside)\n",
                    c.edge_blocks, c.blocks, c.empty_blocks);
        std::printf("energy  the blocks cover %s of the flow's kinetic energy (time-mean |v|^2 over %d of the %d frames "
                    "read)\n",
                    percent_text(c.energy_covered).c_str(), c.frames_sampled, c.frame_count);
    } else {
        std::printf("blocks  none: the %s schedule loops every voxel alike\n", to_string(plan.schedule().options().kind));
    }
    std::printf("memory  about %s: %d input frames held x %s", bytes_text(m.total_bytes).c_str(), m.peak_input_frames,
                bytes_text(m.frame_bytes).c_str());
    std::printf(" + the output frame");
    if (m.mean_bytes) std::printf(" + temporal mean %s", bytes_text(m.mean_bytes).c_str());
    std::printf(" + plan %s", bytes_text(m.plan_bytes).c_str());
    if (m.projection_bytes) std::printf(" + projection %s", bytes_text(m.projection_bytes).c_str());
    if (m.encoder_bytes) std::printf(" + encoder group %s", bytes_text(m.encoder_bytes).c_str());
    if (m.channel_bytes) std::printf(" + scalar channels %s", bytes_text(m.channel_bytes).c_str());
    std::printf("\n");
    std::printf("time    about %s: reading %s (%lld frame loads at %.3g s), blending %s, encoding %s\n",
                seconds_text(t.total_seconds).c_str(), seconds_text(t.read_seconds).c_str(), t.reads, t.read_per_frame,
                seconds_text(t.bake_seconds).c_str(), d.encode ? seconds_text(t.encode_seconds).c_str() : "none");
    std::printf("        measured: %s\n", t.basis.c_str());
    if (!c.warnings.empty()) std::printf("        %zu warning(s), on stderr\n", c.warnings.size());
    std::printf("dry run: nothing written%s\n", d.out_path.empty() ? "" : (" (would write " + d.out_path + ")").c_str());
}

json dry_run_json(const DryRun& d) {
    const BakePlan& plan = *d.plan;
    const ScheduleOptions& so = plan.schedule().options();
    const BakeCoverage& c = d.coverage;
    const BakeMemory& m = d.memory;
    const TimeEstimate& t = d.time;
    const Grid& g = plan.grid();
    json j;
    j["input"] = {{"path", d.input_path},
                  {"frames", d.input_frames},
                  {"dims", {g.dims.x, g.dims.y, g.dims.z}},
                  {"origin", {g.origin.x, g.origin.y, g.origin.z}},
                  {"voxel_size", g.voxel_size}};
    j["output"] = d.out_path.empty() ? json(nullptr) : json{{"path", d.out_path}};
    if (d.encode && !d.out_path.empty()) {
        j["output"]["codec"] = codec_name(d.encode->codec);
        j["output"]["tolerance"] = codec_is_lossy(d.encode->codec) ? d.encode->tolerance : 0.0;
    }
    j["choices"] = d.choices;
    json blocks = json::array();
    for (std::size_t i = 0; i < plan.blocks().size(); ++i) {
        const Block& b = plan.blocks()[i];
        blocks.push_back({{"center", {b.center.x, b.center.y, b.center.z}},
                          {"begin", {b.begin.x, b.begin.y, b.begin.z}},
                          {"end", {b.end.x, b.end.y, b.end.z}},
                          {"phase", plan.schedule().phase(int(i))}});
    }
    j["plan"] = {{"summary", plan.summary()},
                 {"schedule", to_string(so.kind)},
                 {"loop", plan.frame_count()},
                 {"start", so.start},
                 {"step", so.kind == ScheduleKind::staggered ? json(so.step) : json(nullptr)},
                 {"seam_blend", so.kind == ScheduleKind::staggered ? so.seam_blend_frames() : 0},
                 {"frames_needed", plan.required_frames()},
                 {"frames_available", d.input_frames},
                 {"frames_read", {{"first", c.first_frame}, {"last", c.first_frame + c.frame_count - 1}}},
                 {"block_count", plan.blocks().size()},
                 {"block_size", so.kind == ScheduleKind::staggered ? plan.options().block_size : 0},
                 {"blocks", blocks}};
    j["coverage"] = {{"voxels", c.voxels},
                     {"covered_voxels", c.covered_voxels},
                     {"uncovered_voxels", c.uncovered_voxels},
                     {"energy_covered", c.energy_covered},
                     {"frames_sampled", c.frames_sampled},
                     {"edge_blocks", c.edge_blocks},
                     {"empty_blocks", c.empty_blocks}};
    j["memory"] = {{"total_bytes", m.total_bytes},       {"frame_bytes", m.frame_bytes},
                   {"peak_input_frames", m.peak_input_frames}, {"input_bytes", m.input_bytes},
                   {"output_bytes", m.output_bytes},     {"mean_bytes", m.mean_bytes},
                   {"plan_bytes", m.plan_bytes},         {"projection_bytes", m.projection_bytes},
                   {"encoder_bytes", m.encoder_bytes},   {"channel_bytes", m.channel_bytes},
                   {"input_loads", m.input_loads}};
    j["time"] = {{"total_seconds", t.total_seconds},   {"read_seconds", t.read_seconds},
                 {"bake_seconds", t.bake_seconds},     {"encode_seconds", t.encode_seconds},
                 {"read_per_frame", t.read_per_frame}, {"bake_per_frame", t.bake_per_frame},
                 {"encode_per_frame", t.encode_per_frame}, {"frames_timed", t.frames_timed},
                 {"basis", t.basis}};
    j["warnings"] = c.warnings;
    return j;
}

}  // namespace loopfield::cli
