// loopfield CLI — a flow line up the centre of the flow and a block size that covers it, picked
// automatically (`bake --flowline auto`, and the demo).
#pragma once

#include "loopfield/flowline.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::cli {

struct AutoFlowLine {
    FlowLine line;
    int block_size = 0;
    double energy_covered = 0;  // share of the kinetic energy inside the union of the blocks
};

/// The flow's axis, assumed to rise along z (as plumes and fire do): in each z layer, the centroid of the kinetic energy |v|^2 averaged over the
/// frames, over the layers holding at least 5 % of the busiest layer's energy, smoothed over 9
/// layers and kept at 9 points. Block size: the square (Chebyshev) radius r that holds 90 % of a
/// layer's energy around its centroid, 75th percentile over layers, b = ceil(2 r) + 1, clamped to
/// [4, min(nx, ny)]. Reads frames [first, first + count) of `frames` one at a time. `blocks` is n,
/// used to report the energy the blocks cover. Throws Error if the frames hold no motion.
AutoFlowLine pick_flowline(FrameSource& frames, int first, int count, int blocks);

}  // namespace loopfield::cli
