// A geometric multigrid V-cycle for the pressure system, used as a symmetric preconditioner in CG.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "parallel.hpp"

namespace loopfield {
namespace plume {
namespace detail {

/// The pressure operator's stencil at cell (i, j, k) = c of an n-cell grid: A x at c is
/// scale * (diag * x[c] - off). diag counts the open neighbours (the top ghost is always open, Dirichlet);
/// off sums x over the neighbours inside the grid (walls and floor are Neumann: no neighbour).
inline void stencil(glm::ivec3 n, const std::vector<double>& x, int i, int j, int k, std::size_t c, double& diag,
                    double& off) {
    const std::size_t sy = std::size_t(n.x), sz = std::size_t(n.x) * std::size_t(n.y);
    diag = 1.0;
    off = 0.0;
    if (i > 0) { diag += 1; off += x[c - 1]; }
    if (i < n.x - 1) { diag += 1; off += x[c + 1]; }
    if (j > 0) { diag += 1; off += x[c - sy]; }
    if (j < n.y - 1) { diag += 1; off += x[c + sy]; }
    if (k > 0) { diag += 1; off += x[c - sz]; }
    if (k < n.z - 1) off += x[c + sz];
}

/// Approximately solves A z = r for the pressure operator of PressureSolver (Neumann sides and floor,
/// Dirichlet top) with one V-cycle from z = 0: red-black Gauss-Seidel smoothing (red then black before
/// the coarse correction, black then red after, so the cycle is symmetric as CG requires), coarse cells
/// of 2 x 2 x 2 fine cells (sum restriction, constant prolongation, the operator re-discretised on each
/// level), and a fixed number of symmetric sweeps on the coarsest level. Deterministic: each colour's
/// update is independent per cell.
class Multigrid {
public:
    Multigrid(glm::ivec3 cells, const SliceExecutor& exec);

    void apply(const std::vector<double>& r, std::vector<double>& z);
    int level_count() const { return int(levels_.size()); }

private:
    struct Level {
        glm::ivec3 n;
        double scale;  // A_l = scale * (count-of-open-neighbours stencil)
        std::vector<double> x, b, r;
    };
    void cycle(std::size_t l, std::vector<double>& x, const std::vector<double>& b);
    void smooth(const Level& level, std::vector<double>& x, const std::vector<double>& b, int colour) const;
    void residual(const Level& level, const std::vector<double>& x, const std::vector<double>& b,
                  std::vector<double>& r) const;

    const SliceExecutor& exec_;
    std::vector<Level> levels_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
