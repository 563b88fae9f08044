// loopfield — what a bake's blocks cover, and what the bake will hold in memory: the numbers a
// dry run prints and the warnings every front end gives before baking.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "loopfield/bake.hpp"

namespace loopfield {

struct CoverageOptions {
    /// Warn when the blocks' union holds less than this share of the flow's kinetic energy.
    double min_energy_share = 0.5;
    /// Warn when more than this share of the blocks sit at the grid's edge (see BakeCoverage).
    double max_edge_share = 0.25;
    /// Frames read to measure the energy, spread evenly over the frames the plan reads
    /// (first and last included); 0 reads all of them.
    int max_frames = 16;
};

/// The blocks of a plan against the flow they are meant to cover.
struct BakeCoverage {
    int first_frame = 0;      // the input frames the plan reads: [first_frame, first_frame + frame_count)
    int frame_count = 0;
    int frames_sampled = 0;   // of those, read to measure the energy (0 for simple and crossfade)
    std::size_t voxels = 0;
    std::size_t covered_voxels = 0;    // in at least one block; every voxel for simple and crossfade
    std::size_t uncovered_voxels = 0;  // = BakePlan::uncovered_voxels()
    int blocks = 0;
    /// Blocks whose centre lies outside the voxel-centre box on some axis (continuous index u < 0 or
    /// u > n - 1): the block is pushed against the boundary, and blocks past it pile onto the same
    /// voxels. Blocks wholly outside the grid are counted here too, and in empty_blocks.
    int edge_blocks = 0;
    int empty_blocks = 0;
    /// Share of the flow's kinetic energy inside the blocks' union: the time-mean of |v|^2 over the
    /// sampled frames, summed over covered voxels, over the same sum over all voxels. 1 for simple and
    /// crossfade (every voxel loops alike); 0 when the sampled frames hold no motion.
    double energy_covered = 1.0;
    /// One sentence each, for the user: too little energy covered, too many blocks at the edge, no
    /// motion. Empty when the plan looks sound.
    std::vector<std::string> warnings;
};

/// Measures the plan's coverage, reading CoverageOptions::max_frames of the input frames the plan
/// reads (none for simple and crossfade). Throws Error when the input's grid differs from the plan's,
/// when it has fewer than required_frames() frames (naming both numbers), or on a frame with NaN or
/// Inf; Cancelled when control.cancel is set (control.progress is called after each frame read).
BakeCoverage measure_coverage(FrameSource& input, const BakePlan& plan, const CoverageOptions& options = {},
                              const BakeControl& control = {});

/// One line for the user: blocks, energy share, voxels covered and not, blocks at the edge.
std::string describe(const BakeCoverage& coverage);

/// What bake() (and bake_field()) will hold, from the plan alone; nothing is read.
struct BakeMemory {
    std::size_t frame_bytes = 0;     // one dense frame: voxels x 3 x 4 bytes
    /// The most input frames one output frame reads (bake() holds exactly these while making it).
    int peak_input_frames = 0;
    /// Input frames bake() loads in all: the temporal-mean pass (keep_variance with a seam blend)
    /// plus, per output frame, those the previous one did not hold.
    long long input_loads = 0;
    std::size_t input_bytes = 0;       // peak_input_frames x frame_bytes
    std::size_t output_bytes = 0;      // the output frame being made
    std::size_t mean_bytes = 0;        // keep_variance's temporal mean (its double-precision sum while made)
    std::size_t plan_bytes = 0;        // the plan's per-voxel cover groups and phases
    std::size_t projection_bytes = 0;  // --project: the projection's workspace, about 15 doubles a voxel
    std::size_t encoder_bytes = 0;     // encoding: one group of frames_per_group dense frames
    /// Scalar channels (channels.hpp): each holds its input frames, output frame and mean, a float a voxel.
    std::size_t channel_bytes = 0;
    std::size_t total_bytes = 0;       // the sum, the peak of the bake (the compressed output not included)
};

/// Memory of baking `plan`; `frames_per_group` > 0 when the bake encodes (EncodeOptions), 0 when
/// it writes dense frames as they are made. Follows bake()'s loading rule: for each output frame the
/// frames of its cover groups' recipes and of its phase voxels' loop instants. `scalar_channels`:
/// how many channels are baked beside the velocity.
BakeMemory estimate_bake_memory(const BakePlan& plan, int frames_per_group = 0, int scalar_channels = 0);

}  // namespace loopfield
