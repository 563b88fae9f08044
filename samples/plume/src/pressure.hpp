// The pressure Poisson system of the plume's domain, solved by multigrid-preconditioned conjugate gradients.
#pragma once

#include <vector>

#include <glm/vec3.hpp>

#include "multigrid.hpp"
#include "parallel.hpp"

namespace loopfield {
namespace plume {
namespace detail {

/// A phi = b on nx x ny x nz cells with the 7-point Laplacian (A = -h^2 Laplacian): Neumann on the
/// side walls and the floor, Dirichlet phi = 0 in a ghost layer above the top. A is symmetric positive
/// definite; conjugate gradients preconditioned by one multigrid V-cycle (MGPCG) solve it. Every
/// reduction is summed per z-slice in slice order, so results do not depend on the thread count.
class PressureSolver {
public:
    PressureSolver(glm::ivec3 cells, const SliceExecutor& exec);

    struct Result {
        int iterations = 0;
        double relative_residual = 0.0;  ///< ||b - A phi||2 / ||b||2 (0 when b = 0)
    };

    /// phi holds the initial guess (it is ignored when its residual exceeds ||b||) and receives the solution.
    Result solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance, int max_iterations);

private:
    /// q = A s on slice k; returns slice k's part of s . q.
    double multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const;
    double dot(const std::vector<double>& a, const std::vector<double>& b) const;

    glm::ivec3 n_;
    const SliceExecutor& exec_;
    Multigrid multigrid_;
    std::vector<double> r_, z_, s_, q_;
};

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
