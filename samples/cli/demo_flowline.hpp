// loopfield demo — a flow line up a plume's centre and a block size that covers it, picked automatically.
#pragma once

#include "loopfield/flowline.hpp"
#include "loopfield/grid.hpp"

namespace loopfield::cli {

struct DemoFlowLine {
    FlowLine line;
    int block_size = 0;
    double energy_covered = 0;  // share of the kinetic energy inside the union of the blocks
};

/// The plume's axis: in each z layer, the centroid of the kinetic energy |v|^2 averaged over the
/// frames, over the layers holding at least 5 % of the busiest layer's energy, smoothed over 9
/// layers and kept at 9 points. Block size: the square (Chebyshev) radius r that holds 90 % of a
/// layer's energy around its centroid, 75th percentile over layers, b = ceil(2 r) + 1, clamped to
/// [4, min(nx, ny)]. `blocks` is n, used to report the energy the blocks cover.
DemoFlowLine pick_plume_flowline(const Sequence& frames, int blocks);

}  // namespace loopfield::cli
