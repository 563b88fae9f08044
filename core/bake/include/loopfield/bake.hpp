// loopfield — bake a looping field: plan (blocks, schedule, coverage), then stream output frames.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "loopfield/error.hpp"
#include "loopfield/flowline.hpp"
#include "loopfield/grid.hpp"
#include "loopfield/projection.hpp"
#include "loopfield/schedule.hpp"

namespace loopfield {

/// How the blocks' schedules combine where blocks overlap (staggered only).
enum class Overlap {
    average,  // the paper: the plain average of the input frames the covering blocks read
    smooth,   // each voxel loops at its own instant, a smooth blend of the nearby blocks' phases
              // (weights falling off from each block's centre over half a block side)
};
const char* to_string(Overlap overlap);
Overlap parse_overlap(const std::string& name);

/// What voxels that no block covers read (staggered only).
enum class Fill {
    zero,     // zero velocity, as the paper literally leaves them
    simple,   // the simple loop: the whole uncovered region jumps at K-1 -> 0
    nearest,  // the schedule of the block whose centre is nearest (ties: lower index)
    blend,    // the smooth phase of `Overlap::smooth` continued outward: the nearest blocks' phases,
              // weighted by distance, so the loop instant varies smoothly across the whole grid
};
const char* to_string(Fill fill);
Fill parse_fill(const std::string& name);

/// Where each block's loop instant comes from (staggered only).
enum class Phase {
    linear,  // the paper's staircase: block i at i frames, times the step
    flow,    // the time the flow takes to reach the block along the line at its time-averaged speed (Bhat
             // et al.), so the seam travels with the fluid; needs the input (choose.hpp)
};
const char* to_string(Phase phase);
Phase parse_phase(const std::string& name);

/// Where the n blocks sit along the flow line (staggered only).
enum class Placement {
    uniform,   // equal arc length, the paper
    adaptive,  // denser where the input's frames differ most across the loop (the paper's future
               // work); needs the input (choose.hpp)
};
const char* to_string(Placement placement);
Placement parse_placement(const std::string& name);

/// Loop placement searched in the input (choose.hpp): the start, and K within [loop_min, loop_max],
/// that minimise the frame mismatch each block sees at its own loop instant.
struct LoopSearch {
    bool start = false;  // search the start frame
    int loop_min = 0;    // search K in [loop_min, loop_max]; both 0: keep ScheduleOptions::loop
    int loop_max = 0;
    bool active() const { return start || loop_min != 0 || loop_max != 0; }
};

struct BakeOptions {
    ScheduleOptions schedule;
    FlowLine flowline;      // staggered only
    /// The flow line picked from the input, up the centre of its kinetic energy (choose.hpp).
    bool auto_flowline = false;
    int blocks = 50;        // n, points along the flow line (staggered only)
    int block_size = 16;    // b, block side in voxels (staggered only); 0 with auto_flowline: picked too
    Phase phase = Phase::linear;
    Placement placement = Placement::uniform;
    /// Block centres as ascending fractions of the flow line's arc length (what adaptive placement
    /// chose); empty: equal arc length.
    std::vector<double> block_positions;
    LoopSearch search;
    Overlap overlap = Overlap::smooth;
    Fill fill = Fill::blend;
    /// Seam blends (staggered, seam_blend > 0) keep the fluctuation's energy: about the voxel's
    /// temporal mean over the frames read, the blend of fluctuations is divided by sqrt(sum of
    /// squared weights), which restores the variance of a blend of uncorrelated frames (and
    /// over-amplifies correlated ones by as much). Without a seam blend it changes nothing.
    bool keep_variance = true;
    /// Makes each output frame divergence-free (the MAC face divergence, see projection.hpp):
    /// blends whose weights vary in space add divergence the input never had. Linear and per
    /// frame, so the loop stays periodic.
    bool project = false;
    ProjectionOptions projection;  // its threads follow `threads`
    int threads = 0;        // 0: all hardware threads; results are bit-identical for any count

    /// The paper's loop exactly: plain overlap average, nearest fill, no seam blend, no projection.
    static BakeOptions paper();
};

/// The options with ScheduleOptions::fit_step resolved for an input of `input_frames` frames:
/// the blocks' phases spread over the frames beyond start + K + seam blend, at most one frame of
/// phase per frame of block time. Throws Error naming the numbers when even K + seam blend do
/// not fit.
BakeOptions fit_to_input(BakeOptions options, int input_frames);

/// The fewest input frames the options bake from: start + K + seam blend when the step is
/// fit_step (the phases then spread over whatever is left), else the schedule's start + span.
int minimum_input_frames(const BakeOptions& options);

/// Everything the bake decides before reading a frame. Blocks overlap, so each voxel
/// belongs to a cover group — the voxels covered by exactly the same set of blocks —
/// and a group's recipe at frame t is the average over its blocks' input frames.
class BakePlan {
public:
    /// Validates the grid and options; throws Error naming the bad value. `input_frames`, the
    /// input's frame count, resolves ScheduleOptions::fit_step (and is needed only for it).
    /// Choices that need the input's frames (flow phase, adaptive placement, loop search) must
    /// have been made already: plan_bake() in choose.hpp makes them.
    BakePlan(const Grid& grid, const BakeOptions& options, int input_frames = 0);

    const Grid& grid() const { return grid_; }
    const BakeOptions& options() const { return options_; }
    const Schedule& schedule() const { return schedule_; }
    const std::vector<Block>& blocks() const { return blocks_; }
    /// K, the frames the bake makes: the baked field's frame_count() (ScheduleOptions::loop asked for it).
    int frame_count() const { return schedule_.frame_count(); }
    /// Frames the input sequence must have (start + span).
    int required_frames() const { return schedule_.required_frames(); }

    /// Voxels no block covers (0 for simple and crossfade, which need no blocks).
    std::size_t uncovered_voxels() const { return uncovered_; }
    std::size_t group_count() const { return group_blocks_.size(); }
    /// Voxels in group g (some groups are only steps on the way to others and hold none).
    std::size_t group_size(std::size_t group) const { return group_sizes_.at(group); }
    /// Cover group of each voxel (x fastest).
    const std::vector<std::uint32_t>& voxel_groups() const { return voxel_group_; }
    /// The group of voxels that loop at their own phase (smooth overlap, blend fill); no group
    /// has this id when there are none.
    std::uint32_t phase_group() const { return phase_group_; }
    /// Each voxel's loop instant in frames (real; meaningful for voxels of phase_group()).
    const std::vector<float>& voxel_phases() const { return voxel_phase_; }
    /// The input frames and weights group g reads at output frame t, ascending by frame;
    /// blocks reading the same frame merge into one term, so a voxel whose blocks agree
    /// is an exact copy of its input. Not for phase_group() (see voxel_phases()).
    std::vector<FrameWeight> recipe(std::size_t group, long long t) const;
    /// What output frame t reads.
    struct FrameRecipes {
        /// Per group, recipe(g, t); empty for groups holding no voxel and for phase_group().
        std::vector<std::vector<FrameWeight>> groups;
        /// The input frames read, ascending: the frames of every group's recipe and, for the phase
        /// voxels, start + t + jK for each wrap j their phases need (one more on either side, for
        /// rounding; none past required_frames()). What bake() holds in memory for frame t.
        std::vector<int> frames_read;
    };
    FrameRecipes recipes(int t) const;

    /// "staggered, K = 60, start 0, 50 blocks of 16 voxels, fill nearest; needs 109 input frames; ..."
    std::string summary() const;

private:
    Grid grid_;
    BakeOptions options_;
    Schedule schedule_;
    std::vector<Block> blocks_;
    std::vector<std::uint32_t> voxel_group_;
    // Per group: its blocks; empty means the group follows the global recipe (all voxels
    // of simple/crossfade, or the `simple` fill), unless it is the `zero` fill group.
    std::vector<std::vector<int>> group_blocks_;
    std::vector<bool> group_zero_;
    std::vector<std::size_t> group_sizes_;
    std::uint32_t phase_group_ = UINT32_MAX;
    std::vector<float> voxel_phase_;
    float phase_min_ = 0.0f, phase_max_ = 0.0f;  // the phase voxels' lowest and highest phase
    std::size_t uncovered_ = 0;
};

/// Receives each output frame t in 0..K-1, in order. The frame is valid only during the call.
using FrameSink = std::function<void(int t, const Frame& frame)>;

struct BakeControl {
    std::function<void(int done, int total)> progress;  // after each output frame
    const std::atomic<bool>* cancel = nullptr;           // set to true to stop: bake() throws Cancelled before
                                                         // the next frame, or after the last one
};

/// Bakes the loop, one output frame at a time: memory is one output frame plus the
/// input frames that frame reads. Checks that the input's grid matches the plan and
/// that it has required_frames() frames (naming both numbers), and validates every
/// input frame it reads (no NaN or Inf).
void bake(FrameSource& input, const BakePlan& plan, const FrameSink& sink, const BakeControl& control = {});

/// Bakes into K dense frames in memory (the input's grid and fps).
Sequence bake_sequence(FrameSource& input, const BakePlan& plan, const BakeControl& control = {});
/// The same for a sequence in memory, planning with `options` (choices from its frames included,
/// see plan_bake() in choose.hpp).
Sequence bake_sequence(const Sequence& input, const BakeOptions& options, const BakeControl& control = {});

}  // namespace loopfield
