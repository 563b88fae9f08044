#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "loopfield/error.hpp"
#include "poisson.hpp"

namespace loopfield {

const char* to_string(Face face) {
    switch (face) {
        case Face::x_min: return "-x";
        case Face::x_max: return "+x";
        case Face::y_min: return "-y";
        case Face::y_max: return "+y";
        case Face::z_min: return "-z";
        case Face::z_max: return "+z";
    }
    return "?";
}

std::string describe(const PressureBoundaries& boundaries) {
    std::string s;
    for (std::size_t f = 0; f < boundaries.faces.size(); ++f) {
        if (f) s += ", ";
        s += to_string(Face(f));
        s += boundaries.faces[f] == Boundary::dirichlet ? " open" : " wall";
    }
    return s;
}

namespace detail {

OpenFaces open_faces(const PressureBoundaries& boundaries) {
    OpenFaces open{};
    for (std::size_t f = 0; f < open.size(); ++f) open[f] = boundaries.faces[f] == Boundary::dirichlet;
    return open;
}

void check_poisson_setup(const char* who, glm::ivec3 cells, const PressureBoundaries& boundaries) {
    if (std::min({cells.x, cells.y, cells.z}) < 1) {
        std::ostringstream s;
        s << who << ": grid of " << cells.x << " x " << cells.y << " x " << cells.z
          << " cells; each side must be at least 1";
        throw Error(s.str());
    }
    // The solver holds several doubles per cell; refuse sizes whose byte count would overflow.
    if (double(cells.x) * double(cells.y) * double(cells.z) > double(SIZE_MAX / 128))
        throw Error(std::string(who) + ": too many cells for memory");
    for (Boundary b : boundaries.faces)
        if (b != Boundary::neumann && b != Boundary::dirichlet)
            throw Error(std::string(who) + ": a face boundary is neither neumann nor dirichlet (value " +
                        std::to_string(int(b)) + ")");
    if (!boundaries.any_dirichlet())
        throw Error(std::string(who) + ": no open (Dirichlet) face (" + describe(boundaries) +
                    "); with walls on all six faces the pressure is fixed only up to a constant and the "
                    "system is singular, so open at least one face");
}

PoissonSolver::PoissonSolver(glm::ivec3 cells, const PressureBoundaries& boundaries, SliceExecutor& exec)
    : n_(cells),
      count_(std::size_t(cells.x) * std::size_t(cells.y) * std::size_t(cells.z)),
      boundaries_(boundaries),
      open_(open_faces(boundaries)),
      exec_(exec),
      multigrid_(cells, open_, exec) {
    for (auto* v : {&r_, &z_, &s_, &q_}) v->assign(count_, 0.0);
}

double PoissonSolver::multiply_slice(int k, const std::vector<double>& s, std::vector<double>& q) const {
    double part = 0.0;
    for (int j = 0; j < n_.y; ++j)
        for (int i = 0; i < n_.x; ++i) {
            const std::size_t c = std::size_t(i) + std::size_t(n_.x) * (std::size_t(j) + std::size_t(n_.y) * std::size_t(k));
            double diag, off;
            stencil(n_, open_, s, i, j, k, c, diag, off);
            q[c] = diag * s[c] - off;
            part += s[c] * q[c];
        }
    return part;
}

double PoissonSolver::dot(const std::vector<double>& a, const std::vector<double>& b) const {
    const std::size_t slice = std::size_t(n_.x) * std::size_t(n_.y);
    return exec_.sum(n_.z, count_, [&](int k) {
        double s = 0.0;
        for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) s += a[c] * b[c];
        return s;
    });
}

PressureSolver::Result PoissonSolver::solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance,
                                            int max_iterations) {
    const std::size_t slice = std::size_t(n_.x) * std::size_t(n_.y);
    PressureSolver::Result result;
    const double b_norm = std::sqrt(dot(b, b));
    if (b_norm == 0.0) {
        std::fill(phi.begin(), phi.end(), 0.0);
        return result;
    }
    // r = b - A phi for the warm start; a guess worse than zero is dropped.
    exec_.for_each(n_.z, count_, [&](int k) { multiply_slice(k, phi, q_); });
    exec_.for_each(n_.z, count_, [&](int k) {
        for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) r_[c] = b[c] - q_[c];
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
        const double sq = exec_.sum(n_.z, count_, [&](int k) { return multiply_slice(k, s_, q_); });
        const double alpha = sigma / sq;
        const double rr = exec_.sum(n_.z, count_, [&](int k) {
            double part = 0.0;
            for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) {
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
        exec_.for_each(n_.z, count_, [&](int k) {
            for (std::size_t c = slice * std::size_t(k), e = c + slice; c < e; ++c) s_[c] = z_[c] + beta * s_[c];
        });
    }
    result.relative_residual = r_norm / b_norm;
    return result;
}

}  // namespace detail

struct PressureSolver::Impl {
    detail::SliceExecutor exec;
    detail::PoissonSolver solver;

    Impl(glm::ivec3 cells, const PressureBoundaries& boundaries, int threads)
        : exec(threads), solver(cells, boundaries, exec) {}
};

namespace {
void require_state(bool alive) {
    if (!alive) throw Error("pressure solver: used after being moved from");
}
}  // namespace

PressureSolver::PressureSolver(glm::ivec3 cells, const PressureBoundaries& boundaries, int threads) {
    detail::check_poisson_setup("pressure solver", cells, boundaries);
    if (threads < 0) throw Error("pressure solver: thread count is " + std::to_string(threads) + ", must be >= 0");
    impl_ = std::make_unique<Impl>(cells, boundaries, threads);
}

PressureSolver::~PressureSolver() = default;
PressureSolver::PressureSolver(PressureSolver&&) noexcept = default;
PressureSolver& PressureSolver::operator=(PressureSolver&&) noexcept = default;

PressureSolver::Result PressureSolver::solve(std::vector<double>& phi, const std::vector<double>& b, double tolerance,
                                             int max_iterations) {
    require_state(bool(impl_));
    const glm::ivec3 n = impl_->solver.cells();
    const std::size_t count = std::size_t(n.x) * std::size_t(n.y) * std::size_t(n.z);
    if (phi.size() != count || b.size() != count)
        throw Error("pressure solver: phi has " + std::to_string(phi.size()) + " values and b " +
                    std::to_string(b.size()) + ", the grid has " + std::to_string(count) + " cells");
    if (!(std::isfinite(tolerance) && tolerance > 0.0)) {
        std::ostringstream s;
        s << "pressure solver: tolerance is " << tolerance << ", must be finite and > 0";
        throw Error(s.str());
    }
    if (max_iterations < 1)
        throw Error("pressure solver: max_iterations is " + std::to_string(max_iterations) + ", must be at least 1");
    return impl_->solver.solve(phi, b, tolerance, max_iterations);
}

glm::ivec3 PressureSolver::cells() const {
    require_state(bool(impl_));
    return impl_->solver.cells();
}
const PressureBoundaries& PressureSolver::boundaries() const {
    require_state(bool(impl_));
    return impl_->solver.boundaries();
}
int PressureSolver::multigrid_levels() const {
    require_state(bool(impl_));
    return impl_->solver.multigrid_levels();
}

}  // namespace loopfield
