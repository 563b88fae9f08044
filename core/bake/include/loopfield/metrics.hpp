// loopfield — how smooth a loop is, and what it kept (DESIGN.md "Measuring a loop").
#pragma once

#include <vector>

#include "loopfield/grid.hpp"

namespace loopfield {

/// A loop out(0..K-1), taken periodically, against the input frames the bake used.
struct LoopMetrics {
    double seam_ratio = 0;            // max_t RMS_x |out(t+1) - out(t)| / median_f RMS_x |in(f+1) - in(f)|
    int worst_step = 0;               // the t of that max (the step t -> t+1 mod K)
    double voxel_peak_ratio = 0;      // p99.9 over voxels of max_t |out(t+1) - out(t)|, over the input's same figure
    double energy_retention = 0;      // mean |out|^2 / mean |in|^2
    double fluctuation_retention = 0;        // mean |out - m|^2 / mean |in - m|^2, m the input's temporal mean
    double fluctuation_retention_worst = 0;  // the lowest frame's mean |out(t) - m|^2 over the same denominator
    double divergence_ratio = 0;      // RMS central-difference divergence of out, over the input's
    double input_step_rms_median = 0; // the seam ratio's denominator, in velocity units

    // The loop's own artefacts, apart from the input's drift; each loop over input (1: as the input).
    double seam_excess = 0;         // max_t RMS_x |out(t+1) - out(t)| / the input's largest step RMS
    double step_prominence = 0;     // p99 over moving voxels of (largest step / median step), over the input's
    double detail = 0;              // mean |f(t) - (9-frame sliding mean)(t)|^2, over the input's
    double high_k = 0;              // mean spatial energy at |k| > 0.25 cycles per voxel, over the input's
    double input_step_rms_max = 0;  // the seam excess's denominator, in velocity units
};

/// Measures `loop` (K >= 2 frames) against `input` (>= 2 frames: those the bake
/// read, start .. start + span - 1). Both on `grid`; throws Error naming the frame
/// whose size is wrong. With `periodic` false the loop is measured as a plain
/// sequence (no wrap step) exactly as the input is, so loop == input gives 1 for
/// every ratio: the input's own row. The input's step prominence is the mean over
/// up to 4 windows of K consecutive steps (all its steps if it has fewer), spread
/// evenly; the sliding mean of `detail` is 9 frames, or the largest odd count the
/// input (and a non-periodic loop) has if fewer. `threads`: 0 = hardware
/// concurrency; the figures are the same for any count.
LoopMetrics measure_loop(const Grid& grid, const std::vector<const Frame*>& loop,
                         const std::vector<const Frame*>& input, bool periodic = true, int threads = 0);

/// RMS_x |f(t+1) - f(t)| for each t: K values if periodic (the last is K-1 -> 0), else K-1.
std::vector<double> step_rms(const Grid& grid, const std::vector<const Frame*>& frames, bool periodic);

/// Pointers to frames [first, first + count) of a sequence, for the calls above.
std::vector<const Frame*> frame_pointers(const Sequence& sequence, int first = 0, int count = -1);

}  // namespace loopfield
