// The pressure Poisson system of the plume's domain, solved by MIC(0)-preconditioned conjugate gradients.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "parallel.hpp"

namespace loopfield {
namespace plume {
namespace detail {

/// A phi = b on nx x ny x nz cells with the 7-point Laplacian (A = -h^2 Laplacian): Neumann on the
/// side walls and the floor, Dirichlet phi = 0 in a ghost layer above the top. A is symmetric positive
/// definite, so CG converges. The MIC(0) preconditioner is factored on fixed z-slabs (couplings between
/// slabs dropped in the preconditioner only), so its sweeps run in parallel; the slab count depends only
/// on nz, never on the thread count.
class PressureSolver {
public:
    PressureSolver(glm::ivec3 cells, const SliceExecutor& exec);

    struct Result {
        int iterations = 0;
        double relative_residual = 0.0;  ///< ||b - A phi||2 / ||b||2 (0 when b = 0)
    };

    /// phi holds the initial guess (it is ignored when its residual exceeds ||b||) and receives the solution.
    Result solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance, int max_iterations);

    int slab_count() const { return int(slab_start_.size()) - 1; }

private:
    /// q = A s on slice k; returns slice k's part of s . q.
    double multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const;
    void precondition(const std::vector<double>& r, std::vector<double>& z);
    double dot(const std::vector<double>& a, const std::vector<double>& b) const;

    glm::ivec3 n_;
    const SliceExecutor& exec_;
    std::vector<int> slab_start_;  ///< slab s covers slices [slab_start_[s], slab_start_[s + 1])
    std::vector<double> inv_diag_;  ///< MIC(0) factor: 1 / sqrt(e) per cell
    // Sweep coefficients, so that each sweep's dependency along x is one multiply-add:
    std::vector<double> lower_x_;  ///< inv_diag[c] * inv_diag[c - 1] (0 at i = 0)
    std::vector<double> inv_diag2_;  ///< inv_diag[c]^2
    std::vector<double> r_, z_, s_, q_, y_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
