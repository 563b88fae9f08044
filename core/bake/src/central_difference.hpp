// loopfield — the divergence DESIGN.md measures, in one place: the loop measures report it and the
// projection removes it. Private to the bake library.
#pragma once

#include <algorithm>

#include "loopfield/grid.hpp"

namespace loopfield::detail {

/// The derivative at cell e of an axis of n cells, spacing h: (f[hi] - f[lo]) * weight, central
/// inside (hi - lo = 2), one-sided at the two ends (hi - lo = 1), and 0 (weight 0) on an axis of one cell.
struct DerivativeStencil {
    int lo, hi;
    double weight;
};

inline DerivativeStencil derivative_stencil(int e, int n, double h) {
    if (n < 2) return {e, e, 0.0};
    const int lo = std::max(0, e - 1), hi = std::min(n - 1, e + 1);
    return {lo, hi, 1.0 / (double(hi - lo) * h)};
}

/// The divergence of a cell-centred frame at voxel (x, y, z): the sum of the three derivatives.
inline double central_divergence(const Grid& g, const Frame& f, int x, int y, int z) {
    const glm::ivec3 p(x, y, z);
    double div = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
        const DerivativeStencil s = derivative_stencil(p[axis], g.dims[axis], g.voxel_size);
        glm::ivec3 lo = p, hi = p;
        lo[axis] = s.lo;
        hi[axis] = s.hi;
        div += (double(f[g.index(hi.x, hi.y, hi.z)][axis]) - double(f[g.index(lo.x, lo.y, lo.z)][axis])) * s.weight;
    }
    return div;
}

}  // namespace loopfield::detail
