#include "pressure.hpp"

#include <algorithm>
#include <cmath>

namespace loopfield {
namespace plume {
namespace detail {

namespace {
constexpr double kTuning = 0.97;  // MIC(0) blend between IC (0) and full modification (1), Bridson's value
constexpr double kSafety = 0.25;  // fall back to the diagonal when a pivot drops below this fraction of it
constexpr int kSlabThickness = 25;  // slices per preconditioner slab (at most 8 slabs)
}  // namespace

PressureSolver::PressureSolver(glm::ivec3 cells, const SliceExecutor& exec) : n_(cells), exec_(exec) {
    const int slabs = std::max(1, std::min(8, n_.z / kSlabThickness));
    for (int s = 0; s <= slabs; ++s) slab_start_.push_back(int(std::int64_t(n_.z) * s / slabs));
    const std::size_t count = std::size_t(n_.x) * n_.y * n_.z;
    inv_diag_.assign(count, 0.0);
    for (auto* v : {&r_, &z_, &s_, &q_, &y_}) v->assign(count, 0.0);

    const int sx = 1, sy = n_.x, sz = n_.x * n_.y;
    exec_.for_each(slabs, [&](int slab) {
        const int k0 = slab_start_[std::size_t(slab)], k1 = slab_start_[std::size_t(slab) + 1];
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < n_.y; ++j)
                for (int i = 0; i < n_.x; ++i) {
                    const std::size_t c = std::size_t(i + n_.x * (j + n_.y * k));
                    // Diagonal: one per open neighbour; the top ghost is always open (Dirichlet).
                    const double diag = double((i > 0) + (i < n_.x - 1) + (j > 0) + (j < n_.y - 1) + (k > 0) + 1);
                    // Coupling counts of a neighbour in the other two "+" directions (within the slab).
                    double e = diag;
                    if (i > 0) {
                        const double p = inv_diag_[c - sx];
                        const double others = double((j < n_.y - 1) + (k < k1 - 1));
                        e -= p * p + kTuning * others * p * p;
                    }
                    if (j > 0) {
                        const double p = inv_diag_[c - sy];
                        const double others = double((i < n_.x - 1) + (k < k1 - 1));
                        e -= p * p + kTuning * others * p * p;
                    }
                    if (k > k0) {
                        const double p = inv_diag_[c - sz];
                        const double others = double((i < n_.x - 1) + (j < n_.y - 1));
                        e -= p * p + kTuning * others * p * p;
                    }
                    if (e < kSafety * diag) e = diag;
                    inv_diag_[c] = 1.0 / std::sqrt(e);
                }
    });
    lower_x_.assign(count, 0.0);
    inv_diag2_.assign(count, 0.0);
    for (std::size_t c = 0; c < count; ++c) {
        inv_diag2_[c] = inv_diag_[c] * inv_diag_[c];
        if (c % std::size_t(n_.x) != 0) lower_x_[c] = inv_diag_[c] * inv_diag_[c - 1];
    }
}

double PressureSolver::multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const {
    const int sy = n_.x, sz = n_.x * n_.y;
    double part = 0.0;
    for (int j = 0; j < n_.y; ++j)
        for (int i = 0; i < n_.x; ++i) {
            const std::size_t c = std::size_t(i + n_.x * (j + n_.y * k));
            double diag = 1.0, off = 0.0;  // the open top always counts
            if (i > 0) { diag += 1; off += s[c - 1]; }
            if (i < n_.x - 1) { diag += 1; off += s[c + 1]; }
            if (j > 0) { diag += 1; off += s[c - sy]; }
            if (j < n_.y - 1) { diag += 1; off += s[c + sy]; }
            if (k > 0) { diag += 1; off += s[c - sz]; }
            if (k < n_.z - 1) off += s[c + sz];
            q[c] = diag * s[c] - off;
            part += s[c] * q[c];
        }
    return part;
}

void PressureSolver::precondition(const std::vector<double>& r, std::vector<double>& z) {
    const int sy = n_.x, sz = n_.x * n_.y;
    exec_.for_each(slab_count(), [&](int slab) {
        const int k0 = slab_start_[std::size_t(slab)], k1 = slab_start_[std::size_t(slab) + 1];
        // Solve L y = r, then L^T z = y, L's off-diagonals being -inv_diag of the lower neighbour:
        // y[c] = inv_diag[c] * (r[c] + sum over lower neighbours m of inv_diag[m] * y[m]).
        for (int k = k0; k < k1; ++k)
            for (int j = 0; j < n_.y; ++j) {
                const std::size_t row = std::size_t(n_.x) * (std::size_t(j) + std::size_t(n_.y) * k);
                double previous = 0.0;
                for (int i = 0; i < n_.x; ++i) {
                    const std::size_t c = row + std::size_t(i);
                    double t = r[c];
                    if (j > 0) t += inv_diag_[c - sy] * y_[c - sy];
                    if (k > k0) t += inv_diag_[c - sz] * y_[c - sz];
                    previous = lower_x_[c] * previous + inv_diag_[c] * t;
                    y_[c] = previous;
                }
            }
        // z[c] = inv_diag[c] * (y[c] + inv_diag[c] * sum over upper neighbours m of z[m]).
        for (int k = k1 - 1; k >= k0; --k)
            for (int j = n_.y - 1; j >= 0; --j) {
                const std::size_t row = std::size_t(n_.x) * (std::size_t(j) + std::size_t(n_.y) * k);
                double next = 0.0;
                for (int i = n_.x - 1; i >= 0; --i) {
                    const std::size_t c = row + std::size_t(i);
                    double t = 0.0;
                    if (j < n_.y - 1) t += z[c + sy];
                    if (k < k1 - 1) t += z[c + sz];
                    next = inv_diag2_[c] * next + (inv_diag_[c] * y_[c] + inv_diag2_[c] * t);
                    z[c] = next;
                }
            }
    });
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
    precondition(r_, z_);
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
        precondition(r_, z_);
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
