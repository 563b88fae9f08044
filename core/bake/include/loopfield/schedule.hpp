// loopfield — which input frame each block reads at each output frame (DESIGN.md steps 5-6).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace loopfield {

enum class ScheduleKind {
    simple,     // every voxel reads start + (t mod K): the whole field jumps at K-1 -> 0
    crossfade,  // simple, with the first B output frames blended towards frames K..K+B-1
    staggered,  // the paper: block i loops at its own phase, one seam travels along the flow line
};

const char* to_string(ScheduleKind kind);
/// "simple", "crossfade" or "staggered"; throws Error naming the value otherwise.
ScheduleKind parse_schedule_kind(const std::string& name);

struct ScheduleOptions {
    ScheduleKind kind = ScheduleKind::staggered;
    int loop = 60;      // K, output frames per period, >= 2
    int start = 0;      // first input frame used
    int blend = 0;      // crossfade length B in [1, K]; 0 picks K / 2
    /// The largest step <= 1 whose staircase and seam blend fit the input's frames (the
    /// default); a BakePlan given the input's frame count resolves it.
    static constexpr double fit_step = -std::numeric_limits<double>::infinity();
    double step = fit_step;  // staggered phase step: phase_i = round(step * time_i), >= 0, or fit_step
    /// Staggered: each block's time along the flow in frames, non-decreasing from 0 (the flow's
    /// travel time, see choose.hpp); empty means block i at time i, the paper's staircase.
    std::vector<double> block_times;
    /// Staggered: each voxel passes from frame f to f - K over this many frames after its own loop
    /// instant instead of in one step; 0 is the paper's jump, default_seam_blend is 2K/3.
    int seam_blend = default_seam_blend;
    static constexpr int default_seam_blend = -1;
    /// seam_blend with default_seam_blend resolved.
    int seam_blend_frames() const { return seam_blend == default_seam_blend ? int((2 * loop + 1) / 3) : seam_blend; }
};

/// One term of an output voxel: weight * input frame.
struct FrameWeight {
    int frame;
    float weight;
    bool operator==(const FrameWeight& o) const { return frame == o.frame && weight == o.weight; }
};

/// The block x time table of input frame indices. Immutable; cheap to copy.
class Schedule {
public:
    /// `block_count` is the number of flow-line blocks (used by `staggered`; 0 is
    /// allowed for the others). Throws Error naming the bad option.
    Schedule(const ScheduleOptions& options, int block_count);

    const ScheduleOptions& options() const { return options_; }
    /// K, the output frames of one period (ScheduleOptions::loop).
    int frame_count() const { return options_.loop; }
    int block_count() const { return int(phases_.size()); }

    /// phase_i = round(step * time_i) (time_i = i unless block_times are given), rounding
    /// halves away from zero.
    int phase(int block) const;
    /// Input frame block `block` reads at output frame t (any integer; periodic in K):
    /// start + phase_i + ((t - phase_i) mod K), the mod taken non-negative.
    int block_frame(int block, long long t) const;
    /// The recipe at output frame t of a voxel whose loop instant is `phase` (real, in
    /// [0, K)): it reads start + t + jK, the j that puts the frame in [start + phase,
    /// start + phase + K), so an integer phase gives block_frame(). Within seam_blend
    /// frames after the instant it blends that frame (weight w = local time / B) with
    /// the one K later (1 - w), which continues the frames read just before the instant.
    /// One or two terms, ascending by frame, weights summing to 1.
    /// Writes the terms to `out` and returns their count (no allocation: called per voxel).
    int phase_recipe(double phase, long long t, FrameWeight out[2]) const;
    /// The whole-field recipe of `simple` and `crossfade` at output frame t: the input
    /// frames and weights (summing to 1), ascending by frame. For `staggered` this is
    /// the simple loop's recipe (used by the `simple` fill of uncovered voxels).
    std::vector<FrameWeight> global_recipe(long long t) const;

    /// Input frames the plan reads, counted from `start`: max phase + K + seam blend for
    /// staggered (n + K - 1 for the paper's step 1), K + B for crossfade, K for simple.
    int span() const;
    /// Frames the input sequence must have: start + span().
    int required_frames() const { return options_.start + span(); }

private:
    ScheduleOptions options_;
    std::vector<int> phases_;
};

/// Non-negative remainder: mod(-1, K) = K - 1.
inline long long positive_mod(long long a, long long k) {
    const long long r = a % k;
    return r < 0 ? r + k : r;
}

// Inline: the bake calls it for every voxel of every output frame.
inline int Schedule::phase_recipe(double phase, long long t, FrameWeight out[2]) const {
    const int K = options_.loop;
    const double wraps = std::floor((double(t) - phase) / double(K));
    const double local = double(t) - phase - wraps * double(K);  // time since the voxel's last loop instant, [0, K)
    const int frame = options_.start + int(t - (long long)(wraps) * K);
    const int B = options_.kind == ScheduleKind::staggered ? options_.seam_blend : 0;
    const float w = local >= double(B) ? 1.0f : float(local / double(B));
    if (w == 1.0f) {
        out[0] = {frame, 1.0f};
        return 1;
    }
    if (w == 0.0f) {
        out[0] = {frame + K, 1.0f};
        return 1;
    }
    out[0] = {frame, w};
    out[1] = {frame + K, 1.0f - w};
    return 2;
}

}  // namespace loopfield
