// loopfield — the bake's choices made from the input's frames: flow-aligned phases, adaptive block
// placement, and the loop's start and length. They read the input once, then the plan is pure.
#pragma once

#include <string>
#include <vector>

#include "loopfield/bake.hpp"

namespace loopfield {

/// A flow line up the centre of the flow and a block size that covers it.
struct AutoFlowLine {
    FlowLine line;
    int block_size = 0;
    double energy_covered = 0;  // share of the kinetic energy inside the union of the blocks
};

/// The flow's axis, assumed to rise along z (as plumes and fire do): in each z layer, the centroid
/// of the kinetic energy |v|^2 summed over the frames, over the layers holding at least 5 % of the
/// busiest layer's energy, smoothed over 9 layers and kept at 9 points. Block size: the square
/// (Chebyshev) radius r that holds 90 % of a layer's energy around its centroid, 75th percentile
/// over layers, b = ceil(2 r) + 1, clamped to [4, min(nx, ny)]. Reads frames [first, first + count)
/// one at a time. `blocks` is n, used to report the energy the blocks cover. Throws Error if the
/// frames hold no motion.
AutoFlowLine pick_flowline(FrameSource& frames, int first, int count, int blocks);

/// What choose() decided and why, for the tool to print and for tests.
struct Choice {
    /// The options with every choice made: block times (flow phase), block positions (adaptive
    /// placement), start and K (loop search, then switched off). Ready for BakePlan.
    BakeOptions options;
    int frames_read = 0;            // input frames analysed; 0 when no choice needed them
    /// Automatic flow line: the share of the kinetic energy its blocks cover.
    double energy_covered = 0.0;
    /// Flow phase: the flow's travel time, in frames, from the first block to the last at the
    /// time-averaged speed along the line.
    double travel_frames = 0.0;
    /// Loop search: the (start, K) pairs that fit the input, and the chosen one's mismatch over
    /// their median.
    int candidates = 0;
    double mismatch_ratio = 1.0;

    /// One line per choice made, e.g. "loop search: start 6, K = 60, the best of 10 (start, K) that fit:
    /// mismatch 0.66 of their median".
    std::string summary() const;
};

/// The mismatch block i sees at its loop instant, the frame-distance idea of Schödl et al.'s
/// video textures: sum over the block's voxels of |v(start + phase_i + l) - v(start + phase_i + l + K)|^2,
/// averaged over the frames l of its seam blend (l = 0 alone without one; a pair past the input's
/// last frame is taken one frame earlier). Estimated on at most 512 voxels per block, a regular
/// lattice inside it.
///
/// choose() reads every input frame once when a choice needs them (memory: those samples for
/// every frame, 6 KiB per block per frame), and returns the options unchanged otherwise:
/// - BakeOptions::auto_flowline: pick_flowline() over the frames the plan would read from the
///   requested start; the block size too when it is 0. Made first: the choices below use its blocks.
/// - Phase::flow: block times T_i, the travel time from block 0 along the line, in frames, at the
///   magnitude of the time-averaged velocity (over all frames, 3 x 3 x 3 voxels around each of
///   8 points per block interval), floored at a tenth of its median along the line so a stall
///   stays finite. Rounded phases are then round(step * T_i): monotone.
/// - LoopSearch: the start in [0, frames) (or the given one) and K in [loop_min, loop_max] (or the
///   given one) that fit the input and minimise the summed mismatch; the step is fitted per
///   candidate when it is ScheduleOptions::fit_step. Ties go to the earlier start, then shorter K.
/// - Placement::adaptive: the same n blocks at the quantiles of a density 1 + m(u) / mean m along
///   the line, m the mismatch per voxel of the evenly placed blocks at the chosen start and K.
/// Throws Error naming the problem (no (start, K) fits, the line does not move, a frame with NaN).
Choice choose(FrameSource& input, const BakeOptions& options, const BakeControl& control = {});

/// choose(), then the plan for those options over the input's grid and frames.
BakePlan plan_bake(FrameSource& input, const BakeOptions& options, const BakeControl& control = {},
                   Choice* chosen = nullptr);

}  // namespace loopfield
