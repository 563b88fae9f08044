#include "pressure.hpp"

#include <algorithm>
#include <cmath>

namespace loopfield {
namespace plume {
namespace detail {

PressureSolver::PressureSolver(glm::ivec3 cells, const SliceExecutor& exec)
    : n_(cells), exec_(exec), multigrid_(cells, exec) {
    const std::size_t count = std::size_t(n_.x) * n_.y * n_.z;
    for (auto* v : {&r_, &z_, &s_, &q_}) v->assign(count, 0.0);
}

double PressureSolver::multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const {
    double part = 0.0;
    for (int j = 0; j < n_.y; ++j)
        for (int i = 0; i < n_.x; ++i) {
            const std::size_t c = std::size_t(i + n_.x * (j + n_.y * k));
            double diag, off;
            stencil(n_, s, i, j, k, c, diag, off);
            q[c] = diag * s[c] - off;
            part += s[c] * q[c];
        }
    return part;
}

double PressureSolver::dot(const std::vector<double>& a, const std::vector<double>& b) const {
    const std::size_t slice = std::size_t(n_.x) * n_.y;
    return exec_.sum(n_.z, [&](int k) {
        double s = 0.0;
        for (std::size_t c = slice * k, e = c + slice; c < e; ++c) s += a[c] * b[c];
        return s;
    });
}

PressureSolver::Result PressureSolver::solve(std::vector<double>& phi, const std::vector<double>& b,
                                             double tolerance, int max_iterations) {
    const std::size_t slice = std::size_t(n_.x) * n_.y;
    Result result;
    const double b_norm = std::sqrt(dot(b, b));
    if (b_norm == 0.0) {
        std::fill(phi.begin(), phi.end(), 0.0);
        return result;
    }
    // r = b - A phi for the warm start; a guess worse than zero is dropped.
    exec_.for_each(n_.z, [&](int k) { multiply_slice(k, phi, q_); });
    exec_.for_each(n_.z, [&](int k) {
        for (std::size_t c = slice * k, e = c + slice; c < e; ++c) r_[c] = b[c] - q_[c];
    });
    double r_norm = std::sqrt(dot(r_, r_));
    if (r_norm > b_norm) {
        std::fill(phi.begin(), phi.end(), 0.0);
        r_ = b;
        r_norm = b_norm;
    }
    const double target = tolerance * b_norm;
    if (r_norm <= target) {
        result.relative_residual = r_norm / b_norm;
        return result;
    }
    multigrid_.apply(r_, z_);
    s_ = z_;
    double sigma = dot(z_, r_);
    for (int it = 1; it <= max_iterations; ++it) {
        const double sq = exec_.sum(n_.z, [&](int k) { return multiply_slice(k, s_, q_); });
        const double alpha = sigma / sq;
        const double rr = exec_.sum(n_.z, [&](int k) {
            double part = 0.0;
            for (std::size_t c = slice * k, e = c + slice; c < e; ++c) {
                phi[c] += alpha * s_[c];
                r_[c] -= alpha * q_[c];
                part += r_[c] * r_[c];
            }
            return part;
        });
        result.iterations = it;
        r_norm = std::sqrt(rr);
        if (r_norm <= target) break;
        multigrid_.apply(r_, z_);
        const double sigma_next = dot(z_, r_);
        const double beta = sigma_next / sigma;
        sigma = sigma_next;
        exec_.for_each(n_.z, [&](int k) {
            for (std::size_t c = slice * k, e = c + slice; c < e; ++c) s_[c] = z_[c] + beta * s_[c];
        });
    }
    result.relative_residual = r_norm / b_norm;
    return result;
}

}  // namespace detail
}  // namespace plume
}  // namespace loopfield
