// loopfield — how smooth a loop is, and what it kept (DESIGN.md "Measuring a loop").
#pragma once

#include <functional>
#include <vector>

#include "loopfield/grid.hpp"

namespace loopfield {

/// Every loop measure, in one list: the struct below, the C ABI's lf_metrics, the CLI's JSON
/// and the Python Metrics are all made from it. X(type, name, what it measures).
/// A loop out(0..K-1), taken periodically, against the input frames the bake used; the first
/// list says how smooth the loop is and what it kept, the second (from seam_excess) the loop's
/// own artefacts apart from the input's drift, each loop over input (1: as the input); the last two
/// split the divergence ratio by where it is: the outermost layer of voxels, and all the others.
#define LOOPFIELD_LOOP_METRICS(X)                                                                               \
    X(double, seam_ratio, "max_t RMS_x |out(t+1) - out(t)| over the median RMS step of the input")               \
    X(int, worst_step, "the t of that max (the step t -> t+1 mod K)")                                             \
    X(double, voxel_peak_ratio, "p99.9 over voxels of max_t |out(t+1) - out(t)|, over the input's same figure")   \
    X(double, energy_retention, "mean |out|^2 / mean |in|^2")                                                     \
    X(double, fluctuation_retention, "mean |out - m|^2 / mean |in - m|^2, m the input's temporal mean")           \
    X(double, fluctuation_retention_worst, "the lowest frame's mean |out(t) - m|^2 over the same denominator")    \
    X(double, divergence_ratio, "RMS central-difference divergence of out, over the input's")                     \
    X(double, input_step_rms_median, "the seam ratio's denominator, in velocity units")                           \
    X(double, seam_excess, "max_t RMS_x |out(t+1) - out(t)| over the input's largest RMS step")                   \
    X(double, step_prominence, "p99 over moving voxels of (largest step / median step), over the input's")        \
    X(double, detail, "mean |f(t) - (9-frame sliding mean)(t)|^2, over the input's")                              \
    X(double, high_k, "mean spatial energy at |k| > 0.25 cycles per voxel, over the input's")                     \
    X(double, input_step_rms_max, "the seam excess's denominator, in velocity units")                            \
    X(double, divergence_interior_ratio, "divergence_ratio over the voxels off the grid's faces alone")           \
    X(double, divergence_faces_ratio, "divergence_ratio over the outermost layer of voxels alone")

struct LoopMetrics {
#define LOOPFIELD_DECLARE_METRIC(type, name, what) type name = 0;
    LOOPFIELD_LOOP_METRICS(LOOPFIELD_DECLARE_METRIC)
#undef LOOPFIELD_DECLARE_METRIC
};

/// Calls f(name, value, what) for each measure, in the list's order.
template <class F>
void for_each_metric(const LoopMetrics& m, F&& f) {
#define LOOPFIELD_VISIT_METRIC(type, name, what) f(#name, m.name, what);
    LOOPFIELD_LOOP_METRICS(LOOPFIELD_VISIT_METRIC)
#undef LOOPFIELD_VISIT_METRIC
}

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

/// The same figures, streamed from sources, on the loop's grid (throws Error naming both grids if
/// their dimensions differ): each measure loads the frames it needs as it goes, some several times over, so memory
/// is a few frames, about 60 bytes per voxel and at most 256 MB of steps for the step prominence,
/// however many frames there are. Frames are checked (size, NaN, Inf) as they are first loaded.
/// `progress`, if given, is called after each of its passes over the frames.
LoopMetrics measure_loop(FrameSource& loop, FrameSource& input, bool periodic = true, int threads = 0,
                         const std::function<void(int done, int total)>& progress = {});

/// measure_loop over the loop and input frames [start, start + count) (count <= 0: all from
/// start), as front ends call it. Throws Error naming both grids if they differ in any way.
LoopMetrics measure_loop_from(FrameSource& loop, FrameSource& input, int start, int count, bool periodic);

/// RMS_x |f(t+1) - f(t)| for each t: K values if periodic (the last is K-1 -> 0), else K-1.
std::vector<double> step_rms(const Grid& grid, const std::vector<const Frame*>& frames, bool periodic);
/// The same over a source, one frame loaded at a time.
std::vector<double> step_rms(FrameSource& frames, bool periodic);

/// Pointers to frames [first, first + count) of a sequence, for the calls above.
std::vector<const Frame*> frame_pointers(const Sequence& sequence, int first = 0, int count = -1);

}  // namespace loopfield
