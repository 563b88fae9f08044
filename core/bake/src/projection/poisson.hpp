// loopfield — the pressure Poisson operator, its multigrid V-cycle and the MGPCG solver.
// Private to the projection module; the public face is loopfield/projection.hpp.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include <glm/vec3.hpp>

#include "loopfield/projection.hpp"
#include "slice_executor.hpp"

namespace loopfield::detail {

/// Which faces are open (Dirichlet), indexed by Face.
using OpenFaces = std::array<bool, 6>;
OpenFaces open_faces(const PressureBoundaries& boundaries);

/// The operator's stencil at cell (i, j, k) = c of an n-cell grid: A x at c is
/// scale * (diag * x[c] - off). diag counts the cell's neighbours inside the grid plus its open
/// domain faces (the ghost beyond is 0); off sums x over the neighbours inside the grid. A wall
/// (Neumann) face adds nothing. The neighbours are summed in a fixed order (-x, +x, -y, +y, -z, +z).
inline void stencil(glm::ivec3 n, const OpenFaces& open, const std::vector<double>& x, int i, int j, int k,
                    std::size_t c, double& diag, double& off) {
    const std::size_t sy = std::size_t(n.x), sz = std::size_t(n.x) * std::size_t(n.y);
    diag = 0.0;
    off = 0.0;
    if (i > 0) { diag += 1; off += x[c - 1]; } else if (open[0]) diag += 1;
    if (i < n.x - 1) { diag += 1; off += x[c + 1]; } else if (open[1]) diag += 1;
    if (j > 0) { diag += 1; off += x[c - sy]; } else if (open[2]) diag += 1;
    if (j < n.y - 1) { diag += 1; off += x[c + sy]; } else if (open[3]) diag += 1;
    if (k > 0) { diag += 1; off += x[c - sz]; } else if (open[4]) diag += 1;
    if (k < n.z - 1) { diag += 1; off += x[c + sz]; } else if (open[5]) diag += 1;
}

/// Approximately solves A z = r with one V-cycle from z = 0: red-black Gauss-Seidel smoothing (red
/// then black before the coarse correction, black then red after, so the cycle is symmetric as CG
/// requires), coarse cells of 2 x 2 x 2 fine cells (sum restriction, constant prolongation, the
/// operator re-discretised on each level with the same face conditions), and a fixed number of
/// symmetric sweeps on the coarsest level. Deterministic: each colour's update is independent per cell.
class Multigrid {
public:
    Multigrid(glm::ivec3 cells, const OpenFaces& open, SliceExecutor& exec);

    void apply(const std::vector<double>& r, std::vector<double>& z);
    int level_count() const { return int(levels_.size()); }

private:
    struct Level {
        glm::ivec3 n;
        std::size_t count;
        double scale;  // A_l = scale * (the stencil above)
        std::vector<double> x, b, r;
    };
    void cycle(std::size_t l, std::vector<double>& x, const std::vector<double>& b);
    void smooth(const Level& level, std::vector<double>& x, const std::vector<double>& b, int colour) const;
    void residual(const Level& level, const std::vector<double>& x, const std::vector<double>& b,
                  std::vector<double>& r) const;

    OpenFaces open_;
    SliceExecutor& exec_;
    std::vector<Level> levels_;
};

/// Conjugate gradients on A, preconditioned by Multigrid (see PressureSolver). Every reduction is
/// summed per z-slice in slice order.
class PoissonSolver {
public:
    /// Expects valid sizes and at least one open face (PressureSolver and the projection check).
    PoissonSolver(glm::ivec3 cells, const PressureBoundaries& boundaries, SliceExecutor& exec);

    PressureSolver::Result solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance,
                                 int max_iterations);

    glm::ivec3 cells() const { return n_; }
    const PressureBoundaries& boundaries() const { return boundaries_; }
    int multigrid_levels() const { return multigrid_.level_count(); }

private:
    /// q = A s on slice k; returns slice k's part of s . q.
    double multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const;
    double dot(const std::vector<double>& a, const std::vector<double>& b) const;

    glm::ivec3 n_;
    std::size_t count_;
    PressureBoundaries boundaries_;
    OpenFaces open_;
    SliceExecutor& exec_;
    Multigrid multigrid_;
    std::vector<double> r_, z_, s_, q_;
};

/// Throws Error naming the problem: a side below 1, too many cells, or no open face.
void check_poisson_setup(const char* who, glm::ivec3 cells, const PressureBoundaries& boundaries);

}  // namespace loopfield::detail
