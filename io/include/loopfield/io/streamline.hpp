// loopfield — streamlines of a velocity field, for the glTF debug scene.
#pragma once

#include <functional>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/grid.hpp"

namespace loopfield::io {

struct StreamlineOptions {
    double step_voxels = 0.5;  // arc length per RK4 step, in voxel sizes
    int max_steps = 1000;      // per direction
    bool backward = true;      // also trace upstream of the seed
};

/// Traces the streamline through `seed` of the field `velocity(p)` (world
/// coordinates) by RK4 on the unit direction field, so each step advances the
/// same arc length wherever the flow is slow. Stops on leaving the grid's
/// domain box, where the speed falls below 1e-9 times the seed's, or after
/// max_steps. Returned upstream end first, seed included. Throws Error for a
/// seed outside the box, a non-positive step, or max_steps < 1.
std::vector<glm::dvec3> trace_streamline(const std::function<glm::dvec3(const glm::dvec3&)>& velocity,
                                         const glm::dvec3& seed, const Grid& grid,
                                         const StreamlineOptions& options = {});

}  // namespace loopfield::io
