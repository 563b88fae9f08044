// The demo plume's quasi-stationary part as a member of the stationary family
// (stationary_fields.hpp), for the tests and benchmarks that link the plume simulator.
#pragma once

#include <algorithm>
#include <memory>

#include "loopfield/plume.hpp"
#include "stationary_fields.hpp"

namespace loopfield::stationary {

/// Simulates the demo's plume with the grid's dimensions in the demo's domain (1 m wide, so the
/// voxel size is 1 m over the grid's x side; the demo's parameters otherwise) for 80 frames more
/// than asked, and keeps `frames` from where its mean speed settles on.
inline std::unique_ptr<FrameSource> quasi_stationary_plume(const Grid& grid, int frames) {
    plume::PlumeParams p;
    p.dims = grid.dims;
    p.voxel_size = 1.0 / double(grid.dims.x);
    p.frames = frames + 80;
    plume::PlumeResult run = plume::simulate(p);
    const int start = std::min(plume::quasi_stationary_start(run.stats), p.frames - frames);
    Sequence kept;
    kept.grid = run.sequence.grid;
    kept.fps = run.sequence.fps;
    kept.frames.assign(run.sequence.frames.begin() + start, run.sequence.frames.begin() + start + frames);
    return std::make_unique<SequenceSource>(std::move(kept));
}

/// The analytic family and the plume.
inline std::vector<Field> family_with_plume() {
    std::vector<Field> fields = family();
    fields.push_back({"plume", "the demo's smoke plume from where it settles: walls and floor closed, the top open",
                      quasi_stationary_plume, [](const Grid& g) { return centre_line(g, 2); }});
    return fields;
}

}  // namespace loopfield::stationary
