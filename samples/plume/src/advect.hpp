// Advection of grid samples through a MAC velocity: RK2 back-traces, semi-Lagrangian or MacCormack.
#pragma once

#include <vector>

#include "field3.hpp"
#include "loopfield/plume.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace plume {
namespace detail {

/// Fields that share one sample layout: sample (i, j, k) of each sits at (i, j, k) + offset cell units.
/// Samples with index below `region` are advected; the rest (e.g. a ghost layer) keep their values.
struct AdvectedSet {
    std::vector<const Field3*> src;
    std::vector<Field3*> dst;  ///< same dims as src, distinct from it; written
    glm::vec3 offset{0.0f};
    glm::ivec3 region{0};
};

class Advector {
public:
    Advector(Advection mode, glm::ivec3 cells) : mode_(mode), cells_(cells) {}

    /// Takes the velocity that the following advect() calls move along. Back-traces interpolate it
    /// averaged to voxel centres (one vec3 trilinear lookup instead of three staggered ones).
    void set_velocity(const MacVelocity& velocity, const SliceExecutor& exec);

    /// Moves the fields' values along the velocity for `dt_cells` = dt / voxel size (so that the
    /// displacement is velocity * dt_cells cells). Back-trace positions are kept inside the domain.
    /// MacCormack's corrected value is clamped to the range of the samples the semi-Lagrangian step
    /// interpolated, which keeps it free of new extrema.
    void advect(const AdvectedSet& set, float dt_cells, const SliceExecutor& exec);

private:
    // Hot: inlined into the advection loops.
    __attribute__((always_inline)) glm::vec3 velocity_at(glm::vec3 p) const;
    __attribute__((always_inline)) glm::vec3 trace(glm::vec3 p, float dt_cells) const;

    Advection mode_;
    glm::ivec3 cells_;
    std::vector<glm::vec3> centred_;  ///< velocity at voxel centres, x fastest
    // MacCormack scratch, one per advected field: the forward value and its clamp bounds.
    std::vector<Field3> hat_, lo_, hi_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
